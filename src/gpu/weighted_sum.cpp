#include "gpu/weighted_sum.h"

#include <cstdint>
#include <string>
#include <vector>

#include "gpu/gl.h"

namespace tl::gpu {

namespace {

struct Term {  // std430 `struct Term { int layer; float weight; }`
    std::int32_t layer;
    float weight;
};

std::string shapeText(int w, int h, int c, PixelType t) {
    return std::to_string(w) + "x" + std::to_string(h) + "x" + std::to_string(c) + " " + pixelTypeName(t);
}

}  // namespace

// ---- FrameStack --------------------------------------------------------------------------

Expected<FrameStack> FrameStack::create(int width, int height, int layers, PixelType storage) {
    auto t = Texture::create2DArray(width, height, layers, textureFormatFor(storage));
    if (!t) return t.error();
    FrameStack s;
    s.m_texture = std::move(*t);
    s.m_storage = storage;
    return s;
}

Status FrameStack::upload(int layer, ConstImageView frame) { return m_texture.upload(frame, layer); }

// ---- WeightedSumPass ---------------------------------------------------------------------

Expected<WeightedSumPass> WeightedSumPass::create() {
    WeightedSumPass pass;
    auto toFloat = ComputeProgram::load("core/weighted_sum.comp", {"TL_OUT_FORMAT rgba32f"});
    if (!toFloat) return toFloat.error();
    auto toHalf = ComputeProgram::load("core/weighted_sum.comp", {"TL_OUT_FORMAT rgba16f"});
    if (!toHalf) return toHalf.error();
    pass.m_toFloat = std::move(*toFloat);
    pass.m_toHalf = std::move(*toHalf);
    return pass;
}

Status WeightedSumPass::dispatch(const FrameStack& frames, std::span<const int> layers,
                                 std::span<const float> weights, Texture& out) {
    if (layers.empty() || layers.size() != weights.size())
        return Error::internal("gpu::weightedSum was given " + std::to_string(layers.size()) + " layers and " +
                               std::to_string(weights.size()) + " weights");
    if (!out || out.isArray() || out.width() != frames.width() || out.height() != frames.height() ||
        (out.format() != TextureFormat::RGBA32F && out.format() != TextureFormat::RGBA16F))
        return Error::internal("gpu::weightedSum needs an rgba32f or rgba16f texture of " +
                               std::to_string(frames.width()) + "x" + std::to_string(frames.height()));
    std::vector<Term> terms(layers.size());
    for (std::size_t k = 0; k < layers.size(); ++k) {
        if (layers[k] < 0 || layers[k] >= frames.layers())
            return Error::internal("gpu::weightedSum: layer " + std::to_string(layers[k]) + " of a stack of " +
                                   std::to_string(frames.layers()));
        terms[k] = {layers[k], weights[k]};
    }
    const std::size_t bytes = terms.size() * sizeof(Term);
    if (m_terms.size() < bytes) {
        auto b = Buffer::create(std::max<std::size_t>(bytes, 64 * sizeof(Term)));
        if (!b) return b.error();
        m_terms = std::move(*b);
    }
    m_terms.upload(std::span<const Term>(terms));

    const ComputeProgram& program = out.format() == TextureFormat::RGBA16F ? m_toHalf : m_toFloat;
    program.set("u_count", static_cast<int>(terms.size()));
    m_terms.bindBase(BufferTarget::ShaderStorage, 0);
    frames.texture().bindTexture(0);
    out.bindImage(0, Access::Write);
    program.dispatchCovering(frames.width(), frames.height());
    memoryBarrier(Barrier::ImageAccess | Barrier::TextureFetch | Barrier::TextureUpdate);
    return checkGl("the weighted-sum pass");
}

Status WeightedSumPass::run(const FrameStack& frames, std::span<const int> layers, std::span<const float> weights,
                            Texture& out) {
    return dispatch(frames, layers, weights, out);
}

Status WeightedSumPass::run(const FrameStack& frames, std::span<const int> layers, std::span<const float> weights,
                            ImageView out) {
    if (out.width() != frames.width() || out.height() != frames.height() || out.channels() < 1 ||
        out.channels() > 4 || (out.type() != PixelType::Half && out.type() != PixelType::Float))
        return Error::internal("gpu::weightedSum cannot write a " +
                               shapeText(out.width(), out.height(), out.channels(), out.type()) +
                               " image from frames of " + std::to_string(frames.width()) + "x" +
                               std::to_string(frames.height()));
    const TextureFormat format = out.type() == PixelType::Half ? TextureFormat::RGBA16F : TextureFormat::RGBA32F;
    if (!m_out || m_out.width() != out.width() || m_out.height() != out.height() || m_out.format() != format) {
        auto t = Texture::create2D(out.width(), out.height(), format);
        if (!t) return t.error();
        m_out = std::move(*t);
    }
    if (Status s = dispatch(frames, layers, weights, m_out); !s) return s;
    return m_out.download(out);
}

Status WeightedSumPass::run(std::span<const ConstImageView> inputs, std::span<const float> weights, ImageView out) {
    if (inputs.empty() || inputs.size() != weights.size())
        return Error::internal("gpu::weightedSum was given " + std::to_string(inputs.size()) + " images and " +
                               std::to_string(weights.size()) + " weights");
    const ImageSpec& s = inputs[0].spec();
    for (const ConstImageView& in : inputs)
        if (!(in.spec() == s))
            return Error::internal("gpu::weightedSum was given images of " +
                                   shapeText(s.width, s.height, s.channels, s.type) + " and " +
                                   shapeText(in.width(), in.height(), in.channels(), in.type()));
    if (out.channels() != s.channels)
        return Error::internal("gpu::weightedSum cannot write " + std::to_string(out.channels()) +
                               " channels from images of " + std::to_string(s.channels));
    const int k = static_cast<int>(inputs.size());
    if (!m_stack || m_stack.width() != s.width || m_stack.height() != s.height || m_stack.layers() < k ||
        m_stack.storage() != s.type) {
        m_stack = {};  // free the old one before allocating
        auto stack = FrameStack::create(s.width, s.height, k, s.type);
        if (!stack) return stack.error();
        m_stack = std::move(*stack);
    }
    std::vector<int> layers(k);
    for (int i = 0; i < k; ++i) {
        if (Status st = m_stack.upload(i, inputs[i]); !st) return st;
        layers[i] = i;
    }
    return run(m_stack, layers, weights, out);
}

Status weightedSum(Context& context, std::span<const ConstImageView> inputs, std::span<const float> weights,
                   ImageView out) {
    WeightedSumPass* pass = context.cached<WeightedSumPass>();
    if (!pass) {
        auto made = WeightedSumPass::create();
        if (!made) return made.error();
        pass = &context.cache(std::move(*made));
    }
    return pass->run(inputs, weights, out);
}

}  // namespace tl::gpu
