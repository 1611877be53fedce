#pragma once
// Move-only owners of GL buffers and textures: made and freed with their context current, so
// no raw GL name leaves src/gpu/. name() exists for src/gpu/ and its tests only.
//
// Textures hold images of 1–4 channels of u8, u16, half or float (core/image/image.h); their
// storage is RGBA of a chosen format, so a pass reads every frame the same way.
#include <cstddef>
#include <span>

#include "core/error.h"
#include "core/image/image.h"

namespace tl::gpu {

enum class TextureFormat { RGBA8, RGBA16, RGBA16F, RGBA32F };

/// The RGBA format that stores a sample type without loss: u8 → RGBA8 (unorm), u16 → RGBA16,
/// half → RGBA16F, float → RGBA32F.
TextureFormat textureFormatFor(PixelType type);
const char* textureFormatName(TextureFormat f);

enum class Access { Read, Write, ReadWrite };

class Texture {
public:
    Texture() = default;
    ~Texture();
    Texture(Texture&& o) noexcept;
    Texture& operator=(Texture&& o) noexcept;
    Texture(const Texture&) = delete;
    Texture& operator=(const Texture&) = delete;

    /// Immutable storage, one level, nearest filtering, clamped.
    static Expected<Texture> create2D(int width, int height, TextureFormat format);
    static Expected<Texture> create2DArray(int width, int height, int layers, TextureFormat format);

    /// Copy an image (same size, 1–4 channels, any sample type) into a layer (0 for a 2D
    /// texture). Missing channels read as 0 (G, B) and 1 (A); integers are normalized to 0…1.
    Status upload(ConstImageView image, int layer = 0);
    /// Read a 2D texture's first out.channels() channels into out (Half or Float, same size).
    Status download(ImageView out) const;

    /// For sampler / texelFetch in a shader: texture unit `unit`.
    void bindTexture(int unit) const;
    /// For image load/store at image unit `unit`; an array is bound layered.
    void bindImage(int unit, Access access) const;

    int width() const { return m_width; }
    int height() const { return m_height; }
    int layers() const { return m_layers; }
    bool isArray() const { return m_array; }
    TextureFormat format() const { return m_format; }
    explicit operator bool() const { return m_name != 0; }
    unsigned name() const { return m_name; }

private:
    void reset();
    unsigned m_name = 0;
    int m_width = 0, m_height = 0, m_layers = 0;
    bool m_array = false;
    TextureFormat m_format = TextureFormat::RGBA32F;
};

enum class BufferTarget { ShaderStorage, Uniform };

class Buffer {
public:
    Buffer() = default;
    ~Buffer();
    Buffer(Buffer&& o) noexcept;
    Buffer& operator=(Buffer&& o) noexcept;
    Buffer(const Buffer&) = delete;
    Buffer& operator=(const Buffer&) = delete;

    /// `bytes` of storage updated often (GL_DYNAMIC_DRAW), filled from data when given.
    static Expected<Buffer> create(std::size_t bytes, const void* data = nullptr);

    /// Write / read bytes [offset, offset + size) of the buffer; they must lie inside.
    void upload(std::size_t offset, std::span<const std::byte> bytes);
    void download(std::size_t offset, std::span<std::byte> bytes) const;
    template <class T>
    void upload(std::span<const T> values, std::size_t offset = 0) {
        upload(offset, std::as_bytes(values));
    }

    void bindBase(BufferTarget target, int index) const;

    std::size_t size() const { return m_size; }
    explicit operator bool() const { return m_name != 0; }
    unsigned name() const { return m_name; }

private:
    void reset();
    unsigned m_name = 0;
    std::size_t m_size = 0;
};

}  // namespace tl::gpu
