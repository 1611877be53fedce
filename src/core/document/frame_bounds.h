#pragma once
// How far outside its frame a document's pixel coordinates may reach. A point may lie up to one
// frame size beyond each edge (x in [−w, 2w], y in [−h, 2h]), so a shape can start off screen;
// a displacement (a motion vector, a patch offset, a shape's offset) may be up to three frame
// sizes long. Beyond that a value is a slip (y = 468118) that would make a render allocate and
// run without bound, and it is refused with its JSON pointer before anything is rendered.
#include <string>
#include <vector>

#include "core/error.h"
#include "core/document/fields.h"

namespace tl {

struct FrameBounds {
    int width = 0, height = 0;
    std::string frame = "frame";  // what the message calls it: "frame", "photo"

    /// A point [x, y] within the frame and its margin, else an error on `at`.
    Status point(double x, double y, const JsonLocation& at) const;
    /// Every [x, y] of a list (entries of another length are left to the field's own checks).
    Status points(const std::vector<std::vector<float>>& list, const JsonLocation& at) const;
    /// A displacement [dx, dy] at most three frame sizes long on each axis.
    Status displacement(double dx, double dy, const JsonLocation& at) const;
};

}  // namespace tl
