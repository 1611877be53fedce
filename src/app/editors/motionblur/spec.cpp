// The motion blur page's items (docs/project-format.md, mode "motionblur"): GrabCut's rectangle,
// the segmentation scribbles (a brush for layer 1, the erasing brush for background), the HDR
// regions and the objects' picked points. Motions get their editor with the mode's issue.
#include <algorithm>

#include "app/editing/edit_model.h"
#include "app/editors/editors.h"

namespace tl::app::editors {

using namespace editing;
using nlohmann::json;

void registerMotionBlurEditor() {
    EditorSpec spec;
    ItemKind rect = rectKind("rect", "Rectangle", "/rect", "", true);
    rect.colour = [](const json&) { return QColor(255, 220, 90); };
    spec.kinds.push_back(rect);
    ItemKind scribble = pointListKind("scribble", "Scribbles", "/scribbles", "points", "width_px");
    // Background red, the layers from far (cool) to near (warm).
    scribble.colour = [](const json& s) {
        const std::string label = s.is_object() ? s.value("label", "layer1") : "layer1";
        if (label == "background") return QColor(255, 90, 90);
        static const QColor layers[] = {QColor(90, 220, 120), QColor(90, 190, 255), QColor(200, 140, 255), QColor(255, 170, 60)};
        const int k = label.size() == 6 ? label[5] - '1' : 0;
        return layers[std::clamp(k, 0, 3)];
    };
    spec.kinds.push_back(scribble);
    spec.kinds.push_back(rectKind("hdr", "HDR regions", "/hdr", "rect"));
    ItemKind object;
    object.id = "object";
    object.title = "Objects";
    object.pointer = "/objects";
    object.nameKey = "id";
    object.geometry = [](const json& o, double) {
        Geometry g;
        g.shape = Shape::Point;
        if (o.is_object()) g.points = pointsFromJson(json::array({o.value("at", json())}));
        return g;
    };
    object.setGeometry = [](json& o, const Geometry& g, double) {
        if (!g.points.empty()) o["at"] = pointsToJson({g.points[0]})[0];
    };
    object.create = [](const Gesture& g, double) { return json{{"at", pointsToJson({g.points.front()})[0]}}; };
    spec.kinds.push_back(object);
    spec.tools = {{ToolId::Rectangle, "rect", json::object(), "Drag the rectangle around the objects"},
                  {ToolId::Brush, "scribble", {{"label", "layer1"}}, "Drag over an object (layer 1)"},
                  {ToolId::Erase, "scribble", {{"label", "background"}}, "Drag over background"}};
    registerEditorSpec("motionblur", spec);
}

}  // namespace tl::app::editors
