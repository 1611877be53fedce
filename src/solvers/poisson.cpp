#include "solvers/poisson.h"

#include <algorithm>
#include <string>
#include <vector>

#include "core/parallel.h"
#include "solvers/diffusion.h"
#include "solvers/multigrid.h"

namespace tl::solvers {

namespace {

std::string shapeText(ConstImageView v) {
    return std::to_string(v.width()) + "x" + std::to_string(v.height()) + "x" + std::to_string(v.channels());
}

}  // namespace

Expected<Image> poissonFill(ConstImageView image, ConstImageView mask, ConstImageView guide,
                            const PoissonParams& params, Progress& progress, PoissonStats* stats) {
    if (mask.channels() != 1 || !(image.spec().width == guide.width() && image.height() == guide.height() &&
                                  image.channels() == guide.channels()) ||
        mask.width() != image.width() || mask.height() != image.height() || image.channels() < 1 ||
        image.channels() > 4)
        return Error::internal("solvers::poissonFill needs an image and a guide of one shape (1-4 channels) and a "
                               "1-channel mask of their size; got " +
                               shapeText(image) + ", " + shapeText(guide) + " and " + shapeText(mask));
    const int w = image.width(), h = image.height(), ch = image.channels();
    Image out = convert(image, PixelType::Float);
    PoissonStats st;
    if (out.empty()) return out;

    const std::vector<std::uint8_t> inside = constraintMap(mask);
    int x0 = w, y0 = h, x1 = -1, y1 = -1;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            if (inside[std::size_t(y) * w + x]) {
                x0 = std::min(x0, x);
                x1 = std::max(x1, x);
                y0 = std::min(y0, y);
                y1 = std::max(y1, y);
            }
    if (x1 < 0) {
        if (stats) *stats = st;
        return out;
    }
    // The box with a one-pixel border of boundary pixels (where the image allows).
    x0 = std::max(x0 - 1, 0);
    y0 = std::max(y0 - 1, 0);
    x1 = std::min(x1 + 1, w - 1);
    y1 = std::min(y1 + 1, h - 1);
    const int bw = x1 - x0 + 1, bh = y1 - y0 + 1;
    st.regionWidth = bw;
    st.regionHeight = bh;

    Image g = convert(guide.crop(x0, y0, bw, bh), PixelType::Float);
    Image d(bw, bh, ch, PixelType::Float);
    std::vector<std::uint8_t> fixed(std::size_t(bw) * bh);
    for (int y = 0; y < bh; ++y) {
        const float* orow = out.row<float>(y0 + y) + std::size_t(x0) * ch;
        const float* grow = g.row<float>(y);
        float* drow = d.row<float>(y);
        for (int x = 0; x < bw; ++x) {
            const bool free = inside[std::size_t(y0 + y) * w + x0 + x] != 0;
            fixed[std::size_t(y) * bw + x] = !free;
            for (int c = 0; c < ch; ++c) drow[x * ch + c] = free ? 0.0f : orow[x * ch + c] - grow[x * ch + c];
        }
    }

    const mg::Field f = mg::fieldOf(d.view(), fixed.data());
    if (!mg::shutterDiffusionPass(f, mg::PassSettings{}, progress)) return Error::cancelled();
    mg::CycleSettings cs;
    cs.epsilon = params.epsilon;
    cs.tolerance = params.tolerance;
    cs.maxCycles = params.maxCycles;
    const mg::CycleResult r = mg::vcycles(f, cs, progress);
    if (r.cancelled) return Error::cancelled();
    st.cycles = r.cycles;
    st.relativeResidual = r.relativeResidual;

    for (int y = 0; y < bh; ++y) {
        float* orow = out.row<float>(y0 + y) + std::size_t(x0) * ch;
        const float* grow = g.row<float>(y);
        const float* drow = d.row<float>(y);
        for (int x = 0; x < bw; ++x)
            if (!fixed[std::size_t(y) * bw + x])
                for (int c = 0; c < ch; ++c) orow[x * ch + c] = grow[x * ch + c] + drow[x * ch + c];
    }
    if (stats) *stats = st;
    return out;
}

}  // namespace tl::solvers
