#include "temporal/shutter_function.h"

#include <algorithm>
#include <cstring>
#include <string>

#include "core/image/weighted_sum.h"
#include "core/parallel.h"

namespace tl::temporal {

double ShutterFunction::exposure() const {
    double e = 0;
    for (float w : weights) e += w;
    return e;
}

ShutterFunction boxShutter(int frames, int window) {
    frames = std::max(frames, 0);
    if (window <= 0) window = std::max(frames, 1);
    ShutterFunction s;
    s.weights.assign(static_cast<std::size_t>(window), 0.f);
    for (int i = 0; i < std::min(frames, window); ++i) s.weights[static_cast<std::size_t>(i)] = 1.f;
    return s;
}

ShutterFunction deltaShutter(int at, int window) {
    at = std::max(at, 0);
    if (window <= 0) window = at + 1;
    ShutterFunction s;
    s.weights.assign(static_cast<std::size_t>(window), 0.f);
    if (at < window) s.weights[static_cast<std::size_t>(at)] = 1.f;
    return s;
}

Status shutterSum(const ShutterFunction& s, std::span<const ConstImageView> frames, ImageView out, bool normalize) {
    if (static_cast<int>(frames.size()) != s.window() || frames.empty())
        return Error::internal("shutterSum: " + std::to_string(frames.size()) + " frames for a window of " +
                               std::to_string(s.window()) + ".");
    if (out.type() != PixelType::Half && out.type() != PixelType::Float)
        return Error::internal("shutterSum: the output must be half or float.");
    for (const auto& f : frames)
        if (f.width() != out.width() || f.height() != out.height() || f.channels() != out.channels() ||
            f.type() != frames[0].type())
            return Error::internal("shutterSum: frames and output disagree in size, channels or type.");
    const double e = s.exposure();
    std::vector<ConstImageView> used;
    std::vector<float> w;
    for (std::size_t k = 0; k < frames.size(); ++k) {
        if (s.weights[k] == 0.f) continue;
        used.push_back(frames[k]);
        w.push_back(normalize ? static_cast<float>(s.weights[k] / e) : s.weights[k]);
    }
    if (used.empty()) {  // closed shutter: black
        const std::size_t rowBytes = out.spec().rowBytes();
        parallelFor(out.height(), [&](int y0, int y1) {
            for (int y = y0; y < y1; ++y) std::memset(out.rowBytes(y), 0, rowBytes);
        });
        return {};
    }
    if (!weightedSum(used, w, out)) return Error::internal("shutterSum: the weighted sum refused its inputs.");
    return {};
}

}  // namespace tl::temporal
