// The light painting page's items (mode "lightpaint"): light strokes, drawn with the pen (a
// spline through the clicked points) or the brush (a polyline, lit while it is drawn), their
// control points objects {x, y, colour, intensity...}; and the drawings' placement rectangles
// [x, y, w, h]. The tool options give a new stroke its light: colour, intensity per light,
// visible thickness, spacing and trail; the brush's speed mode records when the pointer passed
// each point, so the slow parts are brighter, as in a real exposure.
#include "app/editing/edit_model.h"
#include "app/editors/editors.h"

namespace tl::app::editors {

using namespace editing;
using nlohmann::json;

namespace {

/// The options both stroke tools share; the brush adds its speed mode.
json strokeOptions(bool speed) {
    json o = json::array({
        {{"key", "color"}, {"label", "Colour"}, {"kind", "color"}, {"default", {1.0, 1.0, 1.0}},
         {"description", "Tint of the captured light (linear RGB)"}},
        {{"key", "intensity"}, {"label", "Intensity"}, {"kind", "number"}, {"default", 0.2}, {"min", 0.0}, {"max", 100.0},
         {"step", 0.05}, {"decimals", 3},
         {"description", "Light per sample, in frames of the capture's exposure (a light every spacing px)"}},
        {{"key", "thickness"}, {"label", "Thickness"}, {"kind", "number"}, {"default", 3.0}, {"min", 0.0}, {"max", 500.0},
         {"step", 0.5}, {"description", "Width of the visible trail (px)"}},
        {{"key", "spacing_px"}, {"label", "Spacing"}, {"kind", "number"}, {"default", 2.0}, {"min", 0.1}, {"max", 1000.0},
         {"step", 0.5}, {"description", "A point light every this many pixels along the stroke"}},
        {{"key", "trail"}, {"label", "Trail"}, {"kind", "number"}, {"default", 1.0}, {"min", 0.0}, {"max", 10000.0},
         {"step", 0.1}, {"description", "Brightness of the visible light trail (0: only the light it casts)"}},
    });
    if (speed) {
        o.push_back({{"key", "speed"}, {"label", "Speed mode"}, {"kind", "bool"}, {"default", false},
                     {"description", "Slow is brighter: the pointer's timing becomes each point's t"}});
        o.push_back({{"key", "speed_fps"}, {"label", "fps"}, {"kind", "number"}, {"default", 30.0}, {"min", 0.001},
                     {"max", 10000.0}, {"step", 1.0}, {"description", "Speed mode: frames of exposure per second of dwell"}});
    }
    return o;
}

/// A stroke from a gesture, its light from the tool's options.
json strokeOf(const Gesture& g) {
    const json& o = g.options;
    const bool speed = o.value("speed", false) && g.times.size() == g.points.size();
    json pts = json::array();
    for (std::size_t i = 0; i < g.points.size(); ++i) {
        json p = {{"x", std::round(g.points[i].x() * 1000) / 1000}, {"y", std::round(g.points[i].y() * 1000) / 1000}};
        if (o.contains("color")) p["color"] = o["color"];
        if (o.contains("intensity")) p["intensity"] = o["intensity"];
        if (o.contains("thickness")) p["thickness"] = o["thickness"];
        if (speed) p["t"] = std::round(g.times[i] * 1e4) / 1e4;
        pts.push_back(std::move(p));
    }
    json s = {{"points", pts}};
    for (const char* key : {"spacing_px", "trail"})
        if (o.contains(key)) s[key] = o[key];
    if (speed) {
        s["speed_sensitive"] = true;
        s["speed_fps"] = o.value("speed_fps", 30.0);
    }
    return s;
}

}  // namespace

void registerLightpaintEditor() {
    EditorSpec spec;
    ItemKind stroke = pointObjectListKind("stroke", "Strokes", "/strokes");
    stroke.nameKey = "id";
    stroke.colour = [](const json&) { return QColor(255, 236, 170); };
    stroke.create = [](const Gesture& g, double) { return strokeOf(g); };
    spec.kinds.push_back(stroke);
    spec.kinds.push_back(rectKind("drawing", "Drawings", "/drawings", "rect", false, true));
    ToolBinding pen{ToolId::Pen, "stroke", {{"kind", "spline"}}, "Click the stroke's points (a smooth path)"};
    pen.options = strokeOptions(false);
    ToolBinding brush{ToolId::Brush, "stroke", {{"kind", "polyline"}}, "Drag to paint a light stroke"};
    brush.live = true;  // lit as it is drawn
    brush.options = strokeOptions(true);
    spec.tools = {pen, brush};
    registerEditorSpec("lightpaint", spec);
}

}  // namespace tl::app::editors
