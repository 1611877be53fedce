#include "core/document/frame_bounds.h"

#include <cmath>
#include <sstream>

namespace tl {

Status FrameBounds::point(double x, double y, const JsonLocation& at) const {
    const double w = width, h = height;
    if (x >= -w && x <= 2 * w && y >= -h && y <= 2 * h) return {};
    std::ostringstream os;
    os << "is [" << x << ", " << y << "], outside the " << width << "x" << height << " " << frame
       << " and its margin of one " << frame << " size (x from " << -width << " to " << 2 * width << ", y from "
       << -height << " to " << 2 * height << ").";
    return at.error(os.str());
}

Status FrameBounds::points(const std::vector<std::vector<float>>& list, const JsonLocation& at) const {
    for (std::size_t i = 0; i < list.size(); ++i)
        if (list[i].size() == 2)
            if (Status s = point(list[i][0], list[i][1], at.child(i)); !s) return s;
    return {};
}

Status FrameBounds::displacement(double dx, double dy, const JsonLocation& at) const {
    if (std::abs(dx) <= 3.0 * width && std::abs(dy) <= 3.0 * height) return {};
    std::ostringstream os;
    os << "is [" << dx << ", " << dy << "], longer than the " << width << "x" << height << " " << frame
       << " allows (at most " << 3 * width << " by " << 3 * height << " pixels).";
    return at.error(os.str());
}

}  // namespace tl
