#include "lightpaint/accumulate.h"

#include <immintrin.h>

#include <algorithm>
#include <vector>

#include "core/parallel.h"
#include "gpu/gl.h"
#include "gpu/objects.h"
#include "gpu/program.h"

namespace tl::lightpaint {

namespace {

#define TL_LP_F16C __attribute__((target("avx2,f16c,fma")))

TL_LP_F16C void rowF16C(float* acc, const half* L, const float* c, int n) {
    int i = 0;
    for (; i + 8 <= n; i += 8) {
        __m256 l = _mm256_cvtph_ps(_mm_loadu_si128(reinterpret_cast<const __m128i*>(L + i)));
        __m256 a = _mm256_loadu_ps(acc + i);
        __m256 k = _mm256_loadu_ps(c + i);
        _mm256_storeu_ps(acc + i, _mm256_add_ps(a, _mm256_mul_ps(k, l)));
    }
    for (; i < n; ++i) acc[i] += c[i] * static_cast<float>(L[i]);
}

void rowScalar(float* acc, const half* L, const float* c, int n) {
    for (int i = 0; i < n; ++i) acc[i] += c[i] * static_cast<float>(L[i]);
}

bool hasF16C() {
    static const bool has = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("f16c");
    return has;
}

}  // namespace

Status accumulate(const CaptureBundle& bundle, const Coefficients& c, ImageView acc) {
    std::vector<std::pair<int, const float*>> terms;
    for (const auto& [light, v] : c.terms()) terms.emplace_back(light, v.data());
    std::sort(terms.begin(), terms.end());
    const int n = acc.width() * 3;
    const bool f16c = hasF16C();
    // In groups of images the frame cache can hold at once (all of them for a mapped bundle):
    // each pixel still sums its images in index order, so the grouping never changes a result.
    const std::size_t group = static_cast<std::size_t>(bundle.lightsToHoldAtOnce());
    std::vector<LightImage> held;
    for (std::size_t g0 = 0; g0 < terms.size(); g0 += group) {
        const std::size_t g1 = std::min(terms.size(), g0 + group);
        held.clear();
        for (std::size_t k = g0; k < g1; ++k) {
            auto l = bundle.light(terms[k].first);
            if (!l) return l.error();
            held.push_back(std::move(*l));
        }
        parallelFor(acc.height(), [&](int y0, int y1) {
            for (int y = y0; y < y1; ++y) {
                float* a = acc.row<float>(y);
                for (std::size_t k = g0; k < g1; ++k) {
                    const half* L = held[k - g0].view.row<half>(y);
                    if (f16c) rowF16C(a, L, terms[k].second, n);
                    else rowScalar(a, L, terms[k].second, n);
                }
            }
        });
    }
    return {};
}

namespace {

constexpr int kBatch = 16;

struct AccumulatePass {
    gpu::ComputeProgram program;
    gpu::Texture stack, acc;
    gpu::Buffer coeffs;
};

}  // namespace

Status accumulateGpu(gpu::Context& context, const CaptureBundle& bundle, const Coefficients& c, ImageView acc) {
    AccumulatePass* pass = context.cached<AccumulatePass>();
    if (!pass) {
        AccumulatePass made;
        auto p = gpu::ComputeProgram::load("lightpaint/accumulate.comp");
        if (!p) return p.error();
        made.program = std::move(*p);
        pass = &context.cache(std::move(made));
    }
    const int w = acc.width(), h = acc.height();
    if (!pass->stack || pass->stack.width() != w || pass->stack.height() != h) {
        auto s = gpu::Texture::create2DArray(w, h, kBatch, gpu::TextureFormat::RGBA16F);
        if (!s) return s.error();
        auto a = gpu::Texture::create2D(w, h, gpu::TextureFormat::RGBA32F);
        if (!a) return a.error();
        auto b = gpu::Buffer::create(static_cast<std::size_t>(kBatch) * w * 4 * sizeof(float));
        if (!b) return b.error();
        pass->stack = std::move(*s);
        pass->acc = std::move(*a);
        pass->coeffs = std::move(*b);
    }
    Image acc4(w, h, 4, PixelType::Float);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int k = 0; k < 3; ++k) acc4.row<float>(y)[4 * x + k] = acc.row<float>(y)[3 * x + k];
    if (Status s = pass->acc.upload(acc4.view()); !s) return s;
    std::vector<std::pair<int, const float*>> terms;
    for (const auto& [light, v] : c.terms()) terms.emplace_back(light, v.data());
    std::sort(terms.begin(), terms.end());
    std::vector<float> packed(static_cast<std::size_t>(kBatch) * w * 4);
    for (std::size_t b0 = 0; b0 < terms.size(); b0 += kBatch) {
        const int count = static_cast<int>(std::min<std::size_t>(kBatch, terms.size() - b0));
        for (int k = 0; k < count; ++k) {
            auto l = bundle.light(terms[b0 + k].first);
            if (!l) return l.error();
            if (Status s = pass->stack.upload(l->view, k); !s) return s;
            const float* v = terms[b0 + k].second;
            for (int x = 0; x < w; ++x) {
                float* d = &packed[(static_cast<std::size_t>(k) * w + x) * 4];
                d[0] = v[3 * x];
                d[1] = v[3 * x + 1];
                d[2] = v[3 * x + 2];
                d[3] = 0.0f;
            }
        }
        pass->coeffs.upload(std::span<const float>(packed.data(), static_cast<std::size_t>(count) * w * 4));
        pass->program.set("u_count", count);
        pass->program.set("u_width", w);
        pass->coeffs.bindBase(gpu::BufferTarget::ShaderStorage, 0);
        pass->stack.bindTexture(0);
        pass->acc.bindImage(0, gpu::Access::ReadWrite);
        pass->program.dispatchCovering(w, h);
        gpu::memoryBarrier(gpu::Barrier::ImageAccess | gpu::Barrier::TextureFetch | gpu::Barrier::TextureUpdate);
    }
    if (Status s = gpu::checkGl("the light-painting accumulation pass"); !s) return s;
    if (Status s = pass->acc.download(acc4.view()); !s) return s;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int k = 0; k < 3; ++k) acc.row<float>(y)[3 * x + k] = acc4.row<float>(y)[4 * x + k];
    return {};
}

}  // namespace tl::lightpaint
