#pragma once
// Image buffers: 1–4 interleaved channels of u8, u16, half or float, row-major with a row stride
// in bytes. Image owns its pixels (rows 64-byte aligned); ImageView / ConstImageView borrow them.
// Views convert to and from cv::Mat without copying (half ↔ CV_16F).
//
// Values are whatever the producer says they are: a reader keeps the file's encoded values and
// its tag says how to linearize them (core/color). Alpha, when present, is the last channel and
// Image::alphaAssociated tells whether colour is premultiplied by it.
#include <Imath/half.h>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include <opencv2/core.hpp>

namespace tl {

using half = Imath::half;

enum class PixelType : std::uint8_t { U8, U16, Half, Float };

std::size_t bytesPerSample(PixelType t);
const char* pixelTypeName(PixelType t);

struct ImageSpec {
    int width = 0;
    int height = 0;
    int channels = 0;  // 1–4
    PixelType type = PixelType::Float;

    std::size_t pixelBytes() const { return bytesPerSample(type) * channels; }
    std::size_t rowBytes() const { return pixelBytes() * static_cast<std::size_t>(width); }
    std::size_t pixelCount() const { return static_cast<std::size_t>(width) * height; }
    bool empty() const { return width <= 0 || height <= 0; }
    bool operator==(const ImageSpec&) const = default;
};

/// Sample type for a C++ type: sampleType<float>() == PixelType::Float.
template <class T> constexpr PixelType sampleType();
template <> constexpr PixelType sampleType<std::uint8_t>() { return PixelType::U8; }
template <> constexpr PixelType sampleType<std::uint16_t>() { return PixelType::U16; }
template <> constexpr PixelType sampleType<half>() { return PixelType::Half; }
template <> constexpr PixelType sampleType<float>() { return PixelType::Float; }

template <class Byte>
class BasicImageView {
public:
    BasicImageView() = default;
    BasicImageView(const ImageSpec& spec, Byte* data, std::size_t stride)
        : m_spec(spec), m_data(data), m_stride(stride) {}
    /// A mutable view converts to a const one.
    template <class B2>
    BasicImageView(const BasicImageView<B2>& o)
        requires(std::is_const_v<Byte> && !std::is_const_v<B2>)
        : m_spec(o.spec()), m_data(o.data()), m_stride(o.stride()) {}

    const ImageSpec& spec() const { return m_spec; }
    int width() const { return m_spec.width; }
    int height() const { return m_spec.height; }
    int channels() const { return m_spec.channels; }
    PixelType type() const { return m_spec.type; }
    std::size_t stride() const { return m_stride; }
    Byte* data() const { return m_data; }
    bool empty() const { return m_spec.empty(); }

    Byte* rowBytes(int y) const { return m_data + static_cast<std::size_t>(y) * m_stride; }
    template <class T>
    auto row(int y) const {
        using P = std::conditional_t<std::is_const_v<Byte>, const T, T>;
        return reinterpret_cast<P*>(rowBytes(y));
    }
    /// Sample (x, y, c) of type T; T must match type().
    template <class T>
    auto& at(int x, int y, int c = 0) const { return row<T>(y)[x * m_spec.channels + c]; }

    /// The sub-rectangle [x, x+w) × [y, y+h); must lie inside.
    BasicImageView crop(int x, int y, int w, int h) const {
        ImageSpec s = m_spec;
        s.width = w;
        s.height = h;
        return {s, rowBytes(y) + x * m_spec.pixelBytes(), m_stride};
    }

private:
    ImageSpec m_spec;
    Byte* m_data = nullptr;
    std::size_t m_stride = 0;
};

using ImageView = BasicImageView<std::byte>;
using ConstImageView = BasicImageView<const std::byte>;

class Image {
public:
    Image() = default;
    /// Allocates width × height × channels samples, zero-filled.
    explicit Image(const ImageSpec& spec);
    /// Allocates without filling, for a producer that writes every sample itself (saves a pass
    /// over memory on large frames); the padding at row ends is left as it is too.
    static Image uninitialized(const ImageSpec& spec);
    Image(int width, int height, int channels, PixelType type)
        : Image(ImageSpec{width, height, channels, type}) {}

    Image(Image&&) noexcept = default;
    Image& operator=(Image&&) noexcept = default;
    /// Copies are explicit: clone().
    Image(const Image&) = delete;
    Image& operator=(const Image&) = delete;
    Image clone() const;
    static Image copyOf(ConstImageView v);

    const ImageSpec& spec() const { return m_spec; }
    int width() const { return m_spec.width; }
    int height() const { return m_spec.height; }
    int channels() const { return m_spec.channels; }
    PixelType type() const { return m_spec.type; }
    std::size_t stride() const { return m_stride; }
    bool empty() const { return m_spec.empty(); }
    std::size_t byteSize() const { return m_stride * static_cast<std::size_t>(m_spec.height); }

    ImageView view() { return {m_spec, m_data.get(), m_stride}; }
    ConstImageView view() const { return {m_spec, m_data.get(), m_stride}; }
    operator ImageView() { return view(); }
    operator ConstImageView() const { return view(); }

    template <class T> T* row(int y) { return view().row<T>(y); }
    template <class T> const T* row(int y) const { return view().row<T>(y); }
    template <class T> T& at(int x, int y, int c = 0) { return view().at<T>(x, y, c); }
    template <class T> const T& at(int x, int y, int c = 0) const { return view().at<T>(x, y, c); }

    /// Colour is premultiplied by alpha (the last channel); meaningful for 2 and 4 channels.
    bool alphaAssociated = false;

private:
    struct FreeAligned { void operator()(std::byte* p) const; };
    Image(const ImageSpec& spec, bool zeroFill);
    ImageSpec m_spec;
    std::size_t m_stride = 0;
    std::unique_ptr<std::byte[], FreeAligned> m_data;
};

/// True when both views have the same spec and the same sample values, bit for bit.
bool identical(ConstImageView a, ConstImageView b);

/// Copy pixels of equal spec.
void copyPixels(ConstImageView src, ImageView dst);

/// Convert to another sample type, keeping the channel count. Integer ↔ float maps 0…max to
/// 0…1; float → integer rounds and clamps.
Image convert(ConstImageView src, PixelType to);

/// Sample c of pixel (x, y) as float, whatever the type (integers normalized to 0…1).
float sampleAsFloat(ConstImageView v, int x, int y, int c);

/// How resized() makes a pixel: Area averages what it covers (shrinking), Linear interpolates
/// (enlarging), Nearest copies one source pixel (label images).
enum class Resample { Area, Linear, Nearest };

/// `src` resampled to width × height (≥ 1 each), same type and channels. Half samples are
/// resampled as float.
Image resized(ConstImageView src, int width, int height, Resample how);

// cv::Mat interop without copies. The Mat borrows the view's memory.
int cvDepth(PixelType t);
cv::Mat toMat(ImageView v);
cv::Mat toMat(ConstImageView v);  // the Mat must not be written
/// A view of a Mat's memory; fails (returns an empty view) for depths timelight has no type for.
ImageView viewOf(cv::Mat& m);
ConstImageView viewOf(const cv::Mat& m);

}  // namespace tl
