#include "solvers/diffusion.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/parallel.h"
#include "solvers/multigrid.h"

namespace tl::solvers {

namespace {

std::string shape(ConstImageView v) {
    return std::to_string(v.width()) + "x" + std::to_string(v.height()) + "x" + std::to_string(v.channels());
}

/// Row y of src (any sample type) as float into dst (integers normalized to 0…1).
void rowToFloat(ConstImageView src, int y, float* dst) {
    const int n = src.width() * src.channels();
    switch (src.type()) {
        case PixelType::U8: {
            const auto* r = src.row<std::uint8_t>(y);
            for (int i = 0; i < n; ++i) dst[i] = r[i] * (1.0f / 255.0f);
            break;
        }
        case PixelType::U16: {
            const auto* r = src.row<std::uint16_t>(y);
            for (int i = 0; i < n; ++i) dst[i] = r[i] * (1.0f / 65535.0f);
            break;
        }
        case PixelType::Half: {
            const auto* r = src.row<half>(y);
            for (int i = 0; i < n; ++i) dst[i] = float(r[i]);
            break;
        }
        case PixelType::Float: std::copy_n(src.row<float>(y), n, dst); break;
    }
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
    // One parallel pass over the constraints: copy them as float (into memory not zeroed first,
    // as every sample is written) and find the first non-finite constraint of each row.
    in.values = Image::uninitialized(ImageSpec{w, h, ch, PixelType::Float});
    if (in.values.empty()) return in;
    in.fixed = constraintMap(mask);
    std::vector<int> badColumn(h, -1);  // per row, the first non-finite constraint
    ImageView values = in.values.view();
    parallelFor(h, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y) {
            float* r = values.row<float>(y);
            rowToFloat(constraints, y, r);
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
    const mg::Field f = mg::fieldOf(out.view(), fixed.data());
    mg::PassSettings ps;
    ps.jacobiSmall = params.jacobiSmall;
    ps.jacobiLarge = params.jacobiLarge;
    ps.smallSize = params.smallLevelSize;
    if (!mg::shutterDiffusionPass(f, ps, progress)) return Error::cancelled();
    if (Status s = finishDiffusion(out.view(), fixed, params, progress, stats); !s) return s.error();
    return out;
}

Status finishDiffusion(ImageView values, const std::vector<std::uint8_t>& fixed, const DiffusionParams& params,
                       Progress& progress, DiffusionStats* stats) {
    const mg::Field f = mg::fieldOf(values, fixed.data());
    DiffusionStats st;
    if (params.converged) {
        mg::CycleSettings cs;
        cs.tolerance = params.tolerance;
        cs.maxCycles = params.maxCycles;
        const mg::CycleResult r = mg::pcg(f, cs, progress);
        if (r.cancelled) return Error::cancelled();
        st.cycles = r.cycles;
        st.relativeResidual = r.relativeResidual;
    } else if (stats) {
        st.relativeResidual = mg::relativeResidual(f, 0.0f);
    }
    if (stats) *stats = st;
    return {};
}

}  // namespace tl::solvers
