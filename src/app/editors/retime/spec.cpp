// The retime page's items (mode "retime"): the objects, each by its selection rectangle
// [x, y, w, h] in whole pixels on its start frame; its scribbles (the brush: object, the
// erasing brush: background) and its keyed lasso corrections (keys by input frame).
#include "app/editing/edit_model.h"
#include "app/editors/editors.h"

namespace tl::app::editors {

using namespace editing;
using nlohmann::json;

void registerRetimeEditor() {
    EditorSpec spec;
    ItemKind object = rectKind("object", "Objects", "/objects", "rect", false, true, true);
    object.nameKey = "id";
    const auto boxCreate = object.create;
    // The box selects the object on the frame it was drawn on.
    object.create = [boxCreate](const Gesture& g, double frame) {
        json o = boxCreate(g, frame);
        o["start_frame"] = int(frame);
        return o;
    };
    spec.kinds.push_back(object);
    ItemKind scribble = pointListKind("scribble", "Scribbles", "/objects/*/scribbles", "points", "width");
    scribble.colour = [](const json& s) { return s.is_object() && s.value("erase", false) ? QColor(255, 90, 90) : QColor(90, 220, 120); };
    spec.kinds.push_back(scribble);
    spec.kinds.push_back(keyedShapeKind("lasso", "Lassos", "/objects/*/lassos", Shape::Polygon, "keys", "frame", "points", ""));
    spec.tools = {{ToolId::Rectangle, "object", {{"id", "obj"}}, "Drag a box around the object"},
                  {ToolId::Brush, "scribble", {{"erase", false}}, "Drag over the selected object"},
                  {ToolId::Erase, "scribble", {{"erase", true}}, "Drag over background near the selected object"},
                  {ToolId::Lasso, "lasso", json::object(), "Drag around a correction of the selected object's mask"}};
    registerEditorSpec("retime", spec);
}

}  // namespace tl::app::editors
