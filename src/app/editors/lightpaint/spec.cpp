// The light painting page's items (mode "lightpaint"): light strokes, drawn with the pen (a
// spline through the clicked points) or the brush (a polyline), their control points objects
// {x, y, colour, intensity...}; and the drawings' placement rectangles [x, y, w, h].
#include "app/editing/edit_model.h"
#include "app/editors/editors.h"

namespace tl::app::editors {

using namespace editing;
using nlohmann::json;

void registerLightpaintEditor() {
    EditorSpec spec;
    ItemKind stroke = pointObjectListKind("stroke", "Strokes", "/strokes");
    stroke.nameKey = "id";
    stroke.colour = [](const json&) { return QColor(255, 236, 170); };
    spec.kinds.push_back(stroke);
    spec.kinds.push_back(rectKind("drawing", "Drawings", "/drawings", "rect", false, true));
    spec.tools = {{ToolId::Pen, "stroke", {{"kind", "spline"}}, "Click the stroke's points (a smooth path)"},
                  {ToolId::Brush, "stroke", {{"kind", "polyline"}}, "Drag to paint a light stroke", true}};  // live: lit as it is drawn
    registerEditorSpec("lightpaint", spec);
}

}  // namespace tl::app::editors
