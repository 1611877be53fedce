#include "solvers/gpu/diffusion.h"

#include <algorithm>
#include <string>
#include <utility>

#include "solvers/multigrid.h"

namespace tl::solvers::gpu {

using tl::gpu::Access;
using tl::gpu::Barrier;
using tl::gpu::ComputeProgram;
using tl::gpu::Texture;
using tl::gpu::TextureFormat;

namespace {

// Stage numbers of shaders/solvers/diffusion.comp.
Expected<ComputeProgram> stage(int n) {
    return ComputeProgram::load("solvers/diffusion.comp", {"TL_STAGE " + std::to_string(n)});
}

void barrier() { tl::gpu::memoryBarrier(Barrier::ImageAccess | Barrier::TextureUpdate); }

/// GL errors the current context's debug log collected, as an internal error naming `what`.
Status glErrors(const char* what) {
    tl::gpu::Context* c = tl::gpu::Context::current();
    return c ? c->debugLog().check(what) : Status{};
}

}  // namespace

Expected<DiffusionPass> DiffusionPass::create() {
    DiffusionPass pass;
    ComputeProgram* programs[] = {&pass.m_downFirst, &pass.m_down,   &pass.m_jacobiCoarse,
                                  &pass.m_upCoarse,  &pass.m_upFine, &pass.m_jacobiFine};
    for (int i = 0; i < 6; ++i) {
        auto p = stage(i);
        if (!p) return p.error();
        *programs[i] = std::move(*p);
    }
    return pass;
}

Status DiffusionPass::prepare(int w, int h) {
    if (m_u && m_u.width() == w && m_u.height() == h) return {};
    m_levels.clear();
    auto make = [](Texture& t, int tw, int th, TextureFormat f, int layers = 0) -> Status {
        auto r = layers ? Texture::create2DArray(tw, th, layers, f) : Texture::create2D(tw, th, f);
        if (!r) return r.error();
        t = std::move(*r);
        return {};
    };
    for (auto* t : {&m_values, &m_u, &m_scratch})
        if (Status s = make(*t, w, h, TextureFormat::RGBA32F); !s) return s;
    if (Status s = make(m_mask, w, h, TextureFormat::RGBA8); !s) return s;
    int lw = w, lh = h;
    while (lw > 2 || lh > 2) {
        lw = (lw + 1) / 2;
        lh = (lh + 1) / 2;
        Level l;
        l.w = lw;
        l.h = lh;
        if (Status s = make(l.flag, lw, lh, TextureFormat::RGBA8); !s) return s;
        if (Status s = make(l.infl, lw, lh, TextureFormat::RGBA32F, 4); !s) return s;
        if (Status s = make(l.a, lw, lh, TextureFormat::RGBA32F); !s) return s;
        if (Status s = make(l.b, lw, lh, TextureFormat::RGBA32F); !s) return s;
        m_levels.push_back(std::move(l));
    }
    return glErrors("the diffusion pass's textures");
}

Expected<Image> DiffusionPass::run(ConstImageView mask, ConstImageView constraints, const DiffusionParams& params,
                                   Progress& progress, DiffusionStats* stats) {
    auto prepared = prepareDiffusion(mask, constraints);
    if (!prepared) return prepared.error();
    Image out = std::move(prepared->values);
    if (out.empty()) return out;
    const std::vector<std::uint8_t>& fixed = prepared->fixed;
    const int w = out.width(), h = out.height();
    if (Status s = prepare(w, h); !s) return s.error();

    Image maskImage(w, h, 1, PixelType::U8);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) maskImage.at<std::uint8_t>(x, y) = fixed[std::size_t(y) * w + x] ? 255 : 0;
    if (Status s = m_mask.upload(maskImage); !s) return s.error();
    if (Status s = m_values.upload(out); !s) return s.error();

    auto iterationsFor = [&](int lw, int lh) {
        return std::max(lw, lh) <= params.smallLevelSize ? params.jacobiSmall : params.jacobiLarge;
    };
    const int total = int(m_levels.size()) * 2 + 1;
    int done = 0;

    // Down to 2 × 2.
    for (std::size_t l = 0; l < m_levels.size(); ++l) {
        Level& c = m_levels[l];
        const ComputeProgram& prog = l == 0 ? m_downFirst : m_down;
        if (l == 0) {
            m_mask.bindImage(0, Access::Read);
            m_values.bindImage(1, Access::Read);
        } else {
            m_levels[l - 1].flag.bindImage(0, Access::Read);
            m_levels[l - 1].infl.bindImage(1, Access::Read);
        }
        c.flag.bindImage(2, Access::Write);
        c.infl.bindImage(3, Access::Write);
        c.a.bindImage(4, Access::Write);
        c.b.bindImage(5, Access::Write);
        prog.dispatchCovering(c.w, c.h);
        barrier();
        if (!progress.step("diffusion", ++done, total)) return Error::cancelled();
    }

    auto jacobiCoarse = [&](Level& c, int iterations) {
        for (int it = 0; it < iterations; ++it) {
            c.flag.bindImage(0, Access::Read);
            c.infl.bindImage(1, Access::Read);
            c.a.bindImage(2, Access::Read);
            c.b.bindImage(3, Access::Write);
            m_jacobiCoarse.dispatchCovering(c.w, c.h);
            barrier();
            std::swap(c.a, c.b);  // the result is in a
        }
    };
    auto bindParent = [&](Level& p) {
        p.flag.bindImage(0, Access::Read);
        p.infl.bindImage(1, Access::Read);
        p.a.bindImage(2, Access::Read);
    };

    // The smallest level, then up.
    if (!m_levels.empty()) {
        jacobiCoarse(m_levels.back(), 64);
        for (std::size_t l = m_levels.size() - 1; l-- > 0;) {
            Level& c = m_levels[l];
            bindParent(m_levels[l + 1]);
            c.flag.bindImage(3, Access::Read);
            c.a.bindImage(4, Access::Write);
            m_upCoarse.dispatchCovering(c.w, c.h);
            barrier();
            jacobiCoarse(c, iterationsFor(c.w, c.h));
            if (!progress.step("diffusion", ++done, total)) return Error::cancelled();
        }
    }

    // The finest level.
    int iterations = iterationsFor(w, h);
    if (m_levels.empty()) {
        iterations = 64;
    } else {
        bindParent(m_levels[0]);
    }
    m_upFine.set("u_hasParent", m_levels.empty() ? 0 : 1);
    m_mask.bindImage(3, Access::Read);
    m_values.bindImage(4, Access::Read);
    m_u.bindImage(5, Access::Write);
    m_upFine.dispatchCovering(w, h);
    barrier();
    Texture* src = &m_u;
    Texture* dst = &m_scratch;
    for (int it = 0; it < iterations; ++it) {
        m_mask.bindImage(3, Access::Read);
        src->bindImage(4, Access::Read);
        dst->bindImage(5, Access::Write);
        m_jacobiFine.dispatchCovering(w, h);
        barrier();
        std::swap(src, dst);
    }
    if (Status s = src->download(out); !s) return s.error();
    if (Status s = glErrors("the diffusion pass"); !s) return s.error();
    if (!progress.step("diffusion", ++done, total)) return Error::cancelled();

    if (Status s = finishDiffusion(out.view(), fixed, params, progress, stats); !s) return s.error();
    return out;
}

Expected<Image> diffuse(tl::gpu::Context& context, ConstImageView mask, ConstImageView constraints,
                        const DiffusionParams& params, Progress& progress, DiffusionStats* stats) {
    DiffusionPass* pass = context.cached<DiffusionPass>();
    if (!pass) {
        auto made = DiffusionPass::create();
        if (!made) return made.error();
        pass = &context.cache(std::move(*made));
    }
    return pass->run(mask, constraints, params, progress, stats);
}

}  // namespace tl::solvers::gpu
