#include "app/shortcuts.h"

namespace tl::app {

const std::vector<ShortcutGroup>& studioShortcuts() {
    static const std::vector<ShortcutGroup> groups = {
        {"Tools (in the viewer)",
         {{"V", "select / move: click selects, drag moves, drag a point moves it, double-click a path inserts a point"},
          {"R", "rectangle"},
          {"B", "brush (its width shows as a circle under the cursor)"},
          {"E", "erasing brush (the background or erase meaning)"},
          {"P", "pen: click points, drag for a curved point, Enter or double-click finishes"},
          {"Q", "lasso: drag around; with Alt click by click, Enter finishes"},
          {"H", "hand: drag to pan"},
          {"[  ]", "brush width smaller / larger"},
          {"Esc", "cancel the gesture in progress (the document is untouched); again: select none"},
          {"Backspace", "pen: remove the last point; otherwise delete the selection"},
          {"Delete", "delete the selection, or its selected point"},
          {"Arrows", "nudge the selection 1 px (Shift: 10 px); with nothing selected Left / Right step frames"},
          {"Ctrl+A, Ctrl+D", "select all, select none"},
          {"Shift+click", "add to or remove from the selection; drag on empty space: rubber band"},
          {"K", "set a key at the current frame for the selected items"}}},
        {"Motion blur page",
         {{"R", "the selection rectangle (GrabCut's)"},
          {"B, E", "scribble with the chosen label, background scribble"},
          {"N", "the scribble's next label: layer 1 … 4, background"},
          {"M", "motion vector: drag from an object (or the background) along its motion"},
          {"P", "motion path: click its points from the object, Enter finishes"},
          {"D", "direction segment of a field motion (spins, zooms)"},
          {"U", "brush the area the last direction segment of an object constrains"},
          {"G", "HDR region over clipped highlights"},
          {"X", "mirror axis of reflections"},
          {"Ctrl+I", "import a layer's mask"}}},
        {"Shutter page",
         {{"B, Q", "scribble, lasso where the selected shutter applies (on the current frame)"},
          {"V", "select, move; a selected annotation's frame: corners scale, the handle above rotates (Shift: 15°)"},
          {"K", "key the selected annotation (shape, position, scale, rotation, width) or shutter (weights) here"},
          {"X", "probe: click a pixel to see its interpolated shutter; Esc hides it"}}},
        {"Retime page",
         {{"R", "a new object: its box on this frame"},
          {"B, E", "add to / remove from the selected object: on its start frame its selection, elsewhere a correction of that frame"},
          {"Ctrl+T", "track the selected object through the clip"},
          {"M", "move the selected object (its shift, keyed at this frame)"},
          {"G", "temporal fill: drag around a hole"},
          {"C", "patch fill: drag around a hole"},
          {"U", "the selected patch's source: drag from it to where it copies from, on the frame shown"},
          {"N", "anchor fill: drag from a point in a hole to the point it copies from"},
          {"D", "drag an object along its motion to move it in time (a key here)"}}},
        {"Timeline",
         {{"Space", "play / pause"},
          {"J, L", "play backward / forward (again: 2×, 4×, 8×)"},
          {", .", "one frame back / forward (Shift: 10)"},
          {"Left, Right", "one frame back / forward when nothing is selected"},
          {"Home, End", "the in / out mark, pressed again the first / last frame"},
          {"I, O", "set the in / out mark"},
          {"Keyframe lane", "click a key: go to it; drag: move it in time; Delete: remove it; right-click: interpolation"}}},
        {"Viewer",
         {{"F, 1", "fit, 1:1"},
          {"A, Shift+B, S, W", "show the input, the render, side by side, a split wipe (drag its divider)"},
          {"T", "toggle A and B"},
          {"Wheel, middle drag", "zoom about the cursor, pan"}}},
        {"Project",
         {{"Ctrl+R", "render the preview again"},
          {"Ctrl+Shift+R", "render to a file"},
          {"Ctrl+O, Ctrl+S, Ctrl+Shift+S, Ctrl+W", "open, save, save as, close"},
          {"Ctrl+Z, Ctrl+Shift+Z", "undo, redo (the current project's)"},
          {"Ctrl+1…4", "the mode pages"}}},
    };
    return groups;
}

QString shortcutsHtml() {
    QString html = "<table cellspacing=3>";
    for (const ShortcutGroup& g : studioShortcuts()) {
        html += "<tr><td colspan=2><br><b>" + g.title.toHtmlEscaped() + "</b></td></tr>";
        for (const Shortcut& s : g.shortcuts)
            html += "<tr><td><b>" + s.keys.toHtmlEscaped() + "</b>&nbsp;&nbsp;</td><td>" + s.does.toHtmlEscaped() + "</td></tr>";
    }
    return html + "</table>";
}

}  // namespace tl::app
