#include "gpu/objects.h"

#include <cstring>
#include <utility>
#include <vector>

#include "gpu/gl.h"

namespace tl::gpu {

namespace {

GLenum internalFormat(TextureFormat f) {
    switch (f) {
        case TextureFormat::RGBA8: return GL_RGBA8;
        case TextureFormat::RGBA16: return GL_RGBA16;
        case TextureFormat::RGBA16F: return GL_RGBA16F;
        case TextureFormat::RGBA32F: return GL_RGBA32F;
    }
    return GL_RGBA32F;
}

GLenum pixelFormat(int channels) {
    switch (channels) {
        case 1: return GL_RED;
        case 2: return GL_RG;
        case 3: return GL_RGB;
        default: return GL_RGBA;
    }
}

GLenum pixelType(PixelType t) {
    switch (t) {
        case PixelType::U8: return GL_UNSIGNED_BYTE;
        case PixelType::U16: return GL_UNSIGNED_SHORT;
        case PixelType::Half: return GL_HALF_FLOAT;
        case PixelType::Float: return GL_FLOAT;
    }
    return GL_FLOAT;
}

// Rows of a view go straight to GL when its stride is a whole number of pixels; otherwise
// row by row.
template <class PerRows>
void forUploadRuns(const ImageSpec& spec, std::size_t stride, PerRows f) {
    const std::size_t px = spec.pixelBytes();
    if (stride % px == 0) {
        glPixelStorei(GL_UNPACK_ROW_LENGTH, static_cast<GLint>(stride / px));
        f(0, spec.height);
        glPixelStorei(GL_UNPACK_ROW_LENGTH, 0);
    } else {
        for (int y = 0; y < spec.height; ++y) f(y, 1);
    }
}

std::string sizeText(int w, int h) { return std::to_string(w) + "x" + std::to_string(h); }

}  // namespace

TextureFormat textureFormatFor(PixelType type) {
    switch (type) {
        case PixelType::U8: return TextureFormat::RGBA8;
        case PixelType::U16: return TextureFormat::RGBA16;
        case PixelType::Half: return TextureFormat::RGBA16F;
        case PixelType::Float: return TextureFormat::RGBA32F;
    }
    return TextureFormat::RGBA32F;
}

const char* textureFormatName(TextureFormat f) {
    switch (f) {
        case TextureFormat::RGBA8: return "rgba8";
        case TextureFormat::RGBA16: return "rgba16";
        case TextureFormat::RGBA16F: return "rgba16f";
        case TextureFormat::RGBA32F: return "rgba32f";
    }
    return "?";
}

// ---- Texture -----------------------------------------------------------------------------

Texture::~Texture() { reset(); }
Texture::Texture(Texture&& o) noexcept
    : m_name(std::exchange(o.m_name, 0)), m_width(o.m_width), m_height(o.m_height), m_layers(o.m_layers),
      m_array(o.m_array), m_format(o.m_format) {}
Texture& Texture::operator=(Texture&& o) noexcept {
    if (this != &o) {
        reset();
        m_name = std::exchange(o.m_name, 0);
        m_width = o.m_width;
        m_height = o.m_height;
        m_layers = o.m_layers;
        m_array = o.m_array;
        m_format = o.m_format;
    }
    return *this;
}

void Texture::reset() {
    if (m_name) glDeleteTextures(1, &m_name);
    m_name = 0;
}

Expected<Texture> Texture::create2D(int width, int height, TextureFormat format) {
    if (width <= 0 || height <= 0) return Error::internal("a texture of " + sizeText(width, height) + " pixels");
    Texture t;
    glGenTextures(1, &t.m_name);
    glBindTexture(GL_TEXTURE_2D, t.m_name);
    glTexStorage2D(GL_TEXTURE_2D, 1, internalFormat(format), width, height);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    glBindTexture(GL_TEXTURE_2D, 0);
    t.m_width = width;
    t.m_height = height;
    t.m_layers = 1;
    t.m_format = format;
    if (Status s = checkGl("creating a " + sizeText(width, height) + " " + textureFormatName(format) + " texture"); !s)
        return s.error();
    return t;
}

Expected<Texture> Texture::create2DArray(int width, int height, int layers, TextureFormat format) {
    if (width <= 0 || height <= 0 || layers <= 0)
        return Error::internal("a texture array of " + std::to_string(layers) + " layers of " +
                               sizeText(width, height) + " pixels");
    Texture t;
    glGenTextures(1, &t.m_name);
    glBindTexture(GL_TEXTURE_2D_ARRAY, t.m_name);
    glTexStorage3D(GL_TEXTURE_2D_ARRAY, 1, internalFormat(format), width, height, layers);
    glTexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    glBindTexture(GL_TEXTURE_2D_ARRAY, 0);
    t.m_width = width;
    t.m_height = height;
    t.m_layers = layers;
    t.m_array = true;
    t.m_format = format;
    if (Status s = checkGl("creating a " + std::to_string(layers) + "-layer " + sizeText(width, height) + " " +
                           textureFormatName(format) + " texture array");
        !s)
        return s.error();
    return t;
}

Status Texture::upload(ConstImageView image, int layer) {
    if (image.width() != m_width || image.height() != m_height || image.channels() < 1 ||
        image.channels() > 4 || layer < 0 || layer >= m_layers)
        return Error::internal("uploading a " + sizeText(image.width(), image.height()) + " image to layer " +
                               std::to_string(layer) + " of a " + sizeText(m_width, m_height) + "×" +
                               std::to_string(m_layers) + " texture");
    const GLenum target = m_array ? GL_TEXTURE_2D_ARRAY : GL_TEXTURE_2D;
    glBindTexture(target, m_name);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    const GLenum format = pixelFormat(image.channels()), type = pixelType(image.type());
    forUploadRuns(image.spec(), image.stride(), [&](int y, int rows) {
        const void* p = image.rowBytes(y);
        if (m_array) glTexSubImage3D(target, 0, 0, y, layer, m_width, rows, 1, format, type, p);
        else glTexSubImage2D(target, 0, 0, y, m_width, rows, format, type, p);
    });
    glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
    glBindTexture(target, 0);
    return checkGl("uploading a texture");
}

Status Texture::download(ImageView out) const {
    if (m_array || out.width() != m_width || out.height() != m_height || out.channels() < 1 ||
        out.channels() > 4 || (out.type() != PixelType::Half && out.type() != PixelType::Float))
        return Error::internal("reading a " + sizeText(m_width, m_height) + " texture into a " +
                               sizeText(out.width(), out.height()) + " " + pixelTypeName(out.type()) + " image");
    glBindTexture(GL_TEXTURE_2D, m_name);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    const GLenum format = pixelFormat(out.channels()), type = pixelType(out.type());
    if (out.stride() % out.spec().pixelBytes() == 0) {
        glPixelStorei(GL_PACK_ROW_LENGTH, static_cast<GLint>(out.stride() / out.spec().pixelBytes()));
        glGetTexImage(GL_TEXTURE_2D, 0, format, type, out.data());
        glPixelStorei(GL_PACK_ROW_LENGTH, 0);
    } else {
        // glGetTexImage reads whole images only: through a tight copy.
        std::vector<std::byte> tight(out.spec().rowBytes() * out.height());
        glGetTexImage(GL_TEXTURE_2D, 0, format, type, tight.data());
        for (int y = 0; y < out.height(); ++y)
            std::memcpy(out.rowBytes(y), tight.data() + y * out.spec().rowBytes(), out.spec().rowBytes());
    }
    glPixelStorei(GL_PACK_ALIGNMENT, 4);
    glBindTexture(GL_TEXTURE_2D, 0);
    return checkGl("reading a texture back");
}

void Texture::bindTexture(int unit) const {
    glActiveTexture(GL_TEXTURE0 + unit);
    glBindTexture(m_array ? GL_TEXTURE_2D_ARRAY : GL_TEXTURE_2D, m_name);
    glActiveTexture(GL_TEXTURE0);
}

void Texture::bindImage(int unit, Access access) const {
    const GLenum a = access == Access::Read ? GL_READ_ONLY : access == Access::Write ? GL_WRITE_ONLY : GL_READ_WRITE;
    glBindImageTexture(unit, m_name, 0, m_array ? GL_TRUE : GL_FALSE, 0, a, internalFormat(m_format));
}

// ---- Buffer ------------------------------------------------------------------------------

Buffer::~Buffer() { reset(); }
Buffer::Buffer(Buffer&& o) noexcept : m_name(std::exchange(o.m_name, 0)), m_size(std::exchange(o.m_size, 0)) {}
Buffer& Buffer::operator=(Buffer&& o) noexcept {
    if (this != &o) {
        reset();
        m_name = std::exchange(o.m_name, 0);
        m_size = std::exchange(o.m_size, 0);
    }
    return *this;
}

void Buffer::reset() {
    if (m_name) glDeleteBuffers(1, &m_name);
    m_name = 0;
    m_size = 0;
}

Expected<Buffer> Buffer::create(std::size_t bytes, const void* data) {
    Buffer b;
    glGenBuffers(1, &b.m_name);
    glBindBuffer(GL_COPY_WRITE_BUFFER, b.m_name);
    glBufferData(GL_COPY_WRITE_BUFFER, static_cast<GLsizeiptr>(bytes), data, GL_DYNAMIC_DRAW);
    glBindBuffer(GL_COPY_WRITE_BUFFER, 0);
    b.m_size = bytes;
    if (Status s = checkGl("creating a buffer of " + std::to_string(bytes) + " bytes"); !s) return s.error();
    return b;
}

void Buffer::upload(std::size_t offset, std::span<const std::byte> bytes) {
    glBindBuffer(GL_COPY_WRITE_BUFFER, m_name);
    glBufferSubData(GL_COPY_WRITE_BUFFER, static_cast<GLintptr>(offset), static_cast<GLsizeiptr>(bytes.size()),
                    bytes.data());
    glBindBuffer(GL_COPY_WRITE_BUFFER, 0);
}

void Buffer::download(std::size_t offset, std::span<std::byte> bytes) const {
    glBindBuffer(GL_COPY_READ_BUFFER, m_name);
    glGetBufferSubData(GL_COPY_READ_BUFFER, static_cast<GLintptr>(offset), static_cast<GLsizeiptr>(bytes.size()),
                       bytes.data());
    glBindBuffer(GL_COPY_READ_BUFFER, 0);
}

void Buffer::bindBase(BufferTarget target, int index) const {
    glBindBufferBase(target == BufferTarget::ShaderStorage ? GL_SHADER_STORAGE_BUFFER : GL_UNIFORM_BUFFER,
                     static_cast<GLuint>(index), m_name);
}

}  // namespace tl::gpu
