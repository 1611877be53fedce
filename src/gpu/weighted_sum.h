#pragma once
// The GPU twin of tl::weightedSum (core/image/weighted_sum.h): out(x) = Σ_k w_k · in_k(x), per
// channel, in float, in the order k = 0…K−1, integers normalized to 0…1; output Half or Float.
// twin: shaders/core/weighted_sum.comp. Agrees with the CPU within 1e-3 (tests/gpu): the
// arithmetic is the same, but GL's unorm → float conversion and float → half rounding are the
// driver's.
//
// Frames can stay on the GPU between calls: upload them once into a FrameStack (a 2D array
// texture, one frame per layer) and name the layers each sum uses, e.g. a sliding window over a
// clip that replaces its oldest layer each frame. The result can stay on the GPU too (a Texture)
// or be read back into an Image.
//
// All calls need the context that made the objects current.
#include <span>

#include "core/error.h"
#include "core/image/image.h"
#include "gpu/context.h"
#include "gpu/objects.h"
#include "gpu/program.h"

namespace tl::gpu {

/// `layers` frames of width × height resident on the GPU, stored as RGBA of a sample type
/// (textureFormatFor: Half → RGBA16F, ...). Frames of 1–4 channels; missing ones read as 0.
class FrameStack {
public:
    FrameStack() = default;
    static Expected<FrameStack> create(int width, int height, int layers, PixelType storage);

    /// Copy a frame of the stack's size (any sample type; converted by GL) into a layer.
    Status upload(int layer, ConstImageView frame);

    int width() const { return m_texture.width(); }
    int height() const { return m_texture.height(); }
    int layers() const { return m_texture.layers(); }
    PixelType storage() const { return m_storage; }
    const Texture& texture() const { return m_texture; }
    explicit operator bool() const { return bool(m_texture); }

private:
    Texture m_texture;
    PixelType m_storage = PixelType::Half;
};

class WeightedSumPass {
public:
    /// Compiles shaders/core/weighted_sum.comp (float and half output variants).
    static Expected<WeightedSumPass> create();

    /// out = Σ_k weights[k] · frames[layers[k]]; out is a 2D RGBA32F or RGBA16F texture of the
    /// frames' size and stays on the GPU (barriers for reading it in a later pass are issued).
    Status run(const FrameStack& frames, std::span<const int> layers, std::span<const float> weights, Texture& out);
    /// The same, read back into out (Half or Float, 1–4 channels, the frames' size).
    Status run(const FrameStack& frames, std::span<const int> layers, std::span<const float> weights, ImageView out);
    /// Upload the inputs (K views of one spec) into a stack the pass keeps, then sum and read
    /// back: the same contract as tl::weightedSum, with errors instead of false.
    Status run(std::span<const ConstImageView> inputs, std::span<const float> weights, ImageView out);

private:
    Status dispatch(const FrameStack& frames, std::span<const int> layers, std::span<const float> weights,
                    Texture& out);
    ComputeProgram m_toFloat, m_toHalf;
    Buffer m_terms;
    Texture m_out;
    FrameStack m_stack;
};

/// tl::weightedSum on a context, with the pass (and its scratch textures) cached in the context.
Status weightedSum(Context& context, std::span<const ConstImageView> inputs, std::span<const float> weights,
                   ImageView out);

}  // namespace tl::gpu
