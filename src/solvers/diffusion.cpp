#include "solvers/diffusion.h"

#include <cmath>
#include <string>

#include "core/parallel.h"
#include "solvers/multigrid.h"

namespace tl::solvers {

namespace {

std::string shape(ConstImageView v) {
    return std::to_string(v.width()) + "x" + std::to_string(v.height()) + "x" + std::to_string(v.channels());
}

/// Copy src (any type) into a Float image of its shape.
void toFloat(ConstImageView src, ImageView dst) {
    if (src.type() == PixelType::Float) {
        copyPixels(src, dst);
        return;
    }
    Image f = convert(src, PixelType::Float);
    copyPixels(f.view(), dst);
}

}  // namespace

std::vector<std::uint8_t> constraintMap(ConstImageView mask) {
    const int w = mask.width(), h = mask.height();
    std::vector<std::uint8_t> fixed(std::size_t(w) * h, 0);
    parallelFor(h, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y) {
            std::uint8_t* out = fixed.data() + std::size_t(y) * w;
            switch (mask.type()) {
                case PixelType::U8: {
                    const auto* r = mask.row<std::uint8_t>(y);
                    for (int x = 0; x < w; ++x) out[x] = r[x * mask.channels()] > 127;
                    break;
                }
                case PixelType::U16: {
                    const auto* r = mask.row<std::uint16_t>(y);
                    for (int x = 0; x < w; ++x) out[x] = r[x * mask.channels()] > 32767;
                    break;
                }
                case PixelType::Half: {
                    const auto* r = mask.row<half>(y);
                    for (int x = 0; x < w; ++x) out[x] = float(r[x * mask.channels()]) > 0.5f;
                    break;
                }
                case PixelType::Float: {
                    const auto* r = mask.row<float>(y);
                    for (int x = 0; x < w; ++x) out[x] = r[x * mask.channels()] > 0.5f;
                    break;
                }
            }
        }
    });
    return fixed;
}

Expected<DiffusionInput> prepareDiffusion(ConstImageView mask, ConstImageView constraints) {
    if (mask.channels() != 1 || mask.width() != constraints.width() || mask.height() != constraints.height() ||
        constraints.channels() < 1 || constraints.channels() > 4)
        return Error::internal("solvers::diffuse needs a 1-channel mask and 1–4 constraint channels of one size; got " +
                               shape(mask) + " and " + shape(constraints));
    const int w = constraints.width(), h = constraints.height(), ch = constraints.channels();
    DiffusionInput in;
    in.values = Image(w, h, ch, PixelType::Float);
    if (in.values.empty()) return in;
    toFloat(constraints, in.values.view());
    in.fixed = constraintMap(mask);
    std::vector<int> badColumn(h, -1);  // per row, the first non-finite constraint
    parallelFor(h, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y) {
            const float* r = in.values.row<float>(y);
            const std::uint8_t* fr = in.fixed.data() + std::size_t(y) * w;
            for (int x = 0; x < w && badColumn[y] < 0; ++x) {
                if (!fr[x]) continue;
                float sum = 0.0f;  // NaN or ±Inf in any channel makes the product non-finite
                for (int c = 0; c < ch; ++c) sum += r[x * ch + c] * 0.0f;
                if (sum != 0.0f) badColumn[y] = x;
            }
        }
    });
    for (int y = 0; y < h; ++y)
        if (badColumn[y] >= 0)
            return Error::badInput("the diffusion constraint at pixel (" + std::to_string(badColumn[y]) + ", " +
                                   std::to_string(y) + ") is not a finite number");
    return in;
}

Expected<Image> diffuse(ConstImageView mask, ConstImageView constraints, const DiffusionParams& params,
                        Progress& progress, DiffusionStats* stats) {
    auto prepared = prepareDiffusion(mask, constraints);
    if (!prepared) return prepared.error();
    Image out = std::move(prepared->values);
    const std::vector<std::uint8_t> fixed = std::move(prepared->fixed);
    if (out.empty()) return out;
    const int w = out.width(), h = out.height(), ch = out.channels();

    mg::Field f;
    f.data = out.row<float>(0);
    f.stride = std::ptrdiff_t(out.stride() / sizeof(float));
    f.width = w;
    f.height = h;
    f.channels = ch;
    f.fixed = fixed.data();

    mg::PassSettings ps;
    ps.jacobiSmall = params.jacobiSmall;
    ps.jacobiLarge = params.jacobiLarge;
    ps.smallSize = params.smallLevelSize;
    if (!mg::shutterDiffusionPass(f, ps, progress)) return Error::cancelled();

    DiffusionStats st;
    if (params.converged) {
        mg::CycleSettings cs;
        cs.tolerance = params.tolerance;
        cs.maxCycles = params.maxCycles;
        const mg::CycleResult r = mg::vcycles(f, cs, progress);
        if (r.cancelled) return Error::cancelled();
        st.cycles = r.cycles;
        st.relativeResidual = r.relativeResidual;
    } else if (stats) {
        st.relativeResidual = mg::relativeResidual(f, 0.0f);
    }
    if (stats) *stats = st;
    return out;
}

}  // namespace tl::solvers
