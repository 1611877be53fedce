// The shutter page's items (mode "shutter"): the shutters (by name), and each one's annotations —
// scribbles (the brush; their width the brush's) and lassos — keyed in time, where that shutter
// applies. An annotation goes into the selected shutter.
#include "app/editing/edit_model.h"
#include "app/editors/editors.h"
#include "shutter/presets.h"

namespace tl::app::editors {

using namespace editing;
using nlohmann::json;

void registerShutterEditor() {
    EditorSpec spec;
    ItemKind shutter;
    shutter.id = "shutter";
    shutter.title = "Shutters";
    shutter.pointer = "/shutters";
    shutter.nameKey = "name";
    shutter.geometry = [](const json&, double) { return Geometry{}; };  // drawn through its annotations
    shutter.setGeometry = [](json&, const Geometry&, double) {};
    shutter.create = [](const Gesture&, double) { return json{{"name", "shutter"}}; };
    spec.kinds.push_back(shutter);
    ItemKind annotation = keyedShapeKind("annotation", "Annotations", "/shutters/*/annotations", Shape::Polyline);
    const auto keyedGeometry = annotation.geometry;
    annotation.geometry = [keyedGeometry](const json& a, double t) {
        Geometry g = keyedGeometry(a, t);
        const bool lasso = a.is_object() && a.value("kind", "scribble") == "lasso";
        g.shape = lasso ? Shape::Polygon : Shape::Polyline;
        if (!lasso && a.is_object()) g.width = a.value("width", 24.0);
        return g;
    };
    const auto keyedCreate = annotation.create;
    annotation.create = [keyedCreate](const Gesture& g, double t) {
        json a = keyedCreate(g, t);
        if (g.width > 0) a["width"] = g.width;
        return a;
    };
    spec.kinds.push_back(annotation);
    // The weights' bar graphs offer the preset library (resources/shutters), made for the window.
    spec.valuesPresets = [](int window) {
        std::vector<ValuesPreset> out;
        auto presets = shutter::listPresets();
        if (!presets) return out;
        for (const shutter::Preset& p : *presets) {
            if (p.generator == "setup") continue;  // a whole configuration, not one shutter's weights
            auto f = shutter::generateShutter(p, window);
            if (f) out.push_back({QString::fromStdString(p.label), QString::fromStdString(p.description), f->weights});
        }
        return out;
    };
    spec.tools = {{ToolId::Brush, "annotation", {{"kind", "scribble"}}, "Drag a scribble where the selected shutter applies"},
                  {ToolId::Lasso, "annotation", {{"kind", "lasso"}}, "Drag around where the selected shutter applies"}};
    registerEditorSpec("shutter", spec);
}

}  // namespace tl::app::editors
