#include "core/image/image.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <iterator>
#include <mutex>
#include <utility>
#include <vector>
#include <new>

#include <opencv2/imgproc.hpp>

namespace tl {

std::size_t bytesPerSample(PixelType t) {
    switch (t) {
        case PixelType::U8: return 1;
        case PixelType::U16: return 2;
        case PixelType::Half: return 2;
        case PixelType::Float: return 4;
    }
    return 0;
}

const char* pixelTypeName(PixelType t) {
    switch (t) {
        case PixelType::U8: return "u8";
        case PixelType::U16: return "u16";
        case PixelType::Half: return "half";
        case PixelType::Float: return "float";
    }
    return "?";
}

namespace {

// Pixel blocks are allocated with a 64-byte header holding their size, so a freed large block
// can be kept for the next image of the same size. A fresh large block comes from the kernel as
// untouched pages, and the first touch of each page faults: a 1080p RGBA float buffer is 8100
// faults, which on a render that makes a few full-frame buffers costs more than the arithmetic
// (a studio preview re-renders the same sizes again and again; so does a sequence render).
constexpr std::size_t kAlign = 64;
constexpr std::size_t kRecycleMin = std::size_t(1) << 20;    // smaller blocks: malloc's own reuse
constexpr std::size_t kRecycleKeep = std::size_t(256) << 20; // at most this much kept unused

class BlockRecycler {
public:
    std::byte* take(std::size_t bytes) {
        if (bytes < kRecycleMin) return nullptr;
        std::lock_guard lock(m_mutex);
        for (auto it = m_blocks.rbegin(); it != m_blocks.rend(); ++it)  // the most recent first
            if (it->first == bytes) {
                std::byte* p = it->second;
                m_kept -= bytes;
                m_blocks.erase(std::next(it).base());
                return p;
            }
        return nullptr;
    }
    /// Keeps the block (true) or leaves it to the caller to free.
    bool give(std::byte* block, std::size_t bytes) {
        if (bytes < kRecycleMin || bytes > kRecycleKeep) return false;
        std::vector<std::byte*> drop;
        {
            std::lock_guard lock(m_mutex);
            m_blocks.emplace_back(bytes, block);
            m_kept += bytes;
            while (m_kept > kRecycleKeep) {  // the oldest go first
                m_kept -= m_blocks.front().first;
                drop.push_back(m_blocks.front().second);
                m_blocks.erase(m_blocks.begin());
            }
        }
        for (std::byte* p : drop) std::free(p);
        return true;
    }

private:
    std::mutex m_mutex;
    std::vector<std::pair<std::size_t, std::byte*>> m_blocks;  // (payload bytes, block)
    std::size_t m_kept = 0;
};

BlockRecycler& recycler() {
    static auto* r = new BlockRecycler;  // never destroyed: images may outlive static destruction
    return *r;
}

/// A block of `bytes` payload bytes, 64-byte aligned, its size in the header before it.
std::byte* allocatePixels(std::size_t bytes) {
    std::byte* block = recycler().take(bytes);
    if (!block) block = static_cast<std::byte*>(std::aligned_alloc(kAlign, bytes + kAlign));
    if (!block) throw std::bad_alloc();
    std::memcpy(block, &bytes, sizeof bytes);
    return block + kAlign;
}

}  // namespace

void Image::FreeAligned::operator()(std::byte* p) const {
    if (!p) return;
    std::byte* block = p - kAlign;
    std::size_t bytes = 0;
    std::memcpy(&bytes, block, sizeof bytes);
    if (!recycler().give(block, bytes)) std::free(block);
}

Image::Image(const ImageSpec& spec) : Image(spec, true) {}

Image Image::uninitialized(const ImageSpec& spec) { return Image(spec, false); }

Image::Image(const ImageSpec& spec, bool zeroFill) : m_spec(spec) {
    if (spec.empty()) {
        m_spec = ImageSpec{0, 0, spec.channels, spec.type};
        return;
    }
    m_stride = (spec.rowBytes() + kAlign - 1) / kAlign * kAlign;
    std::size_t bytes = m_stride * static_cast<std::size_t>(spec.height);
    std::byte* p = allocatePixels(bytes);
    if (zeroFill) std::memset(p, 0, bytes);
    m_data.reset(p);
}

Image Image::clone() const {
    Image out = copyOf(view());
    out.alphaAssociated = alphaAssociated;
    return out;
}

Image Image::copyOf(ConstImageView v) {
    Image out(v.spec());
    copyPixels(v, out.view());
    return out;
}

bool identical(ConstImageView a, ConstImageView b) {
    if (!(a.spec() == b.spec())) return false;
    for (int y = 0; y < a.height(); ++y)
        if (std::memcmp(a.rowBytes(y), b.rowBytes(y), a.spec().rowBytes()) != 0) return false;
    return true;
}

void copyPixels(ConstImageView src, ImageView dst) {
    for (int y = 0; y < src.height(); ++y)
        std::memcpy(dst.rowBytes(y), src.rowBytes(y), src.spec().rowBytes());
}

namespace {
template <class T>
float toFloat(T v) {
    if constexpr (std::is_same_v<T, std::uint8_t>) return v * (1.0f / 255.0f);
    else if constexpr (std::is_same_v<T, std::uint16_t>) return v * (1.0f / 65535.0f);
    else return static_cast<float>(v);
}
template <class T>
T fromFloat(float f) {
    if constexpr (std::is_same_v<T, std::uint8_t>)
        return static_cast<T>(std::lround(std::clamp(std::isnan(f) ? 0.f : f, 0.f, 1.f) * 255.f));
    else if constexpr (std::is_same_v<T, std::uint16_t>)
        return static_cast<T>(std::lround(std::clamp(std::isnan(f) ? 0.f : f, 0.f, 1.f) * 65535.f));
    else return static_cast<T>(f);
}
template <class S, class D>
void convertRows(ConstImageView src, ImageView dst) {
    int n = src.width() * src.channels();
    for (int y = 0; y < src.height(); ++y) {
        const S* s = src.row<S>(y);
        D* d = dst.row<D>(y);
        for (int i = 0; i < n; ++i) d[i] = fromFloat<D>(toFloat(s[i]));
    }
}
template <class S>
void convertFrom(ConstImageView src, ImageView dst) {
    switch (dst.type()) {
        case PixelType::U8: convertRows<S, std::uint8_t>(src, dst); break;
        case PixelType::U16: convertRows<S, std::uint16_t>(src, dst); break;
        case PixelType::Half: convertRows<S, half>(src, dst); break;
        case PixelType::Float: convertRows<S, float>(src, dst); break;
    }
}
}  // namespace

Image convert(ConstImageView src, PixelType to) {
    ImageSpec s = src.spec();
    s.type = to;
    Image out(s);
    if (src.type() == to) {
        copyPixels(src, out.view());
        return out;
    }
    switch (src.type()) {
        case PixelType::U8: convertFrom<std::uint8_t>(src, out.view()); break;
        case PixelType::U16: convertFrom<std::uint16_t>(src, out.view()); break;
        case PixelType::Half: convertFrom<half>(src, out.view()); break;
        case PixelType::Float: convertFrom<float>(src, out.view()); break;
    }
    return out;
}

float sampleAsFloat(ConstImageView v, int x, int y, int c) {
    switch (v.type()) {
        case PixelType::U8: return toFloat(v.at<std::uint8_t>(x, y, c));
        case PixelType::U16: return toFloat(v.at<std::uint16_t>(x, y, c));
        case PixelType::Half: return toFloat(v.at<half>(x, y, c));
        case PixelType::Float: return v.at<float>(x, y, c);
    }
    return 0.f;
}

int cvDepth(PixelType t) {
    switch (t) {
        case PixelType::U8: return CV_8U;
        case PixelType::U16: return CV_16U;
        case PixelType::Half: return CV_16F;
        case PixelType::Float: return CV_32F;
    }
    return CV_32F;
}

cv::Mat toMat(ImageView v) {
    return cv::Mat(v.height(), v.width(), CV_MAKETYPE(cvDepth(v.type()), v.channels()), v.data(),
                   v.stride());
}

cv::Mat toMat(ConstImageView v) {
    return cv::Mat(v.height(), v.width(), CV_MAKETYPE(cvDepth(v.type()), v.channels()),
                   const_cast<std::byte*>(v.data()), v.stride());
}

namespace {
bool typeOfDepth(int depth, PixelType& t) {
    switch (depth) {
        case CV_8U: t = PixelType::U8; return true;
        case CV_16U: t = PixelType::U16; return true;
        case CV_16F: t = PixelType::Half; return true;
        case CV_32F: t = PixelType::Float; return true;
        default: return false;
    }
}
}  // namespace

ImageView viewOf(cv::Mat& m) {
    PixelType t;
    if (m.dims != 2 || m.channels() < 1 || m.channels() > 4 || !typeOfDepth(m.depth(), t)) return {};
    return {ImageSpec{m.cols, m.rows, m.channels(), t}, reinterpret_cast<std::byte*>(m.data), m.step[0]};
}

ConstImageView viewOf(const cv::Mat& m) {
    PixelType t;
    if (m.dims != 2 || m.channels() < 1 || m.channels() > 4 || !typeOfDepth(m.depth(), t)) return {};
    return {ImageSpec{m.cols, m.rows, m.channels(), t}, reinterpret_cast<const std::byte*>(m.data),
            m.step[0]};
}

Image resized(ConstImageView src, int width, int height, Resample how) {
    width = std::max(width, 1);
    height = std::max(height, 1);
    if (src.type() == PixelType::Half) {
        Image f = convert(src, PixelType::Float);
        Image r = resized(f.view(), width, height, how);
        return convert(r.view(), PixelType::Half);
    }
    Image out = Image::uninitialized({width, height, src.channels(), src.type()});
    cv::Mat dst = toMat(out.view());
    const int interpolation = how == Resample::Area ? cv::INTER_AREA : how == Resample::Linear ? cv::INTER_LINEAR : cv::INTER_NEAREST;
    cv::resize(toMat(src), dst, cv::Size(width, height), 0, 0, interpolation);
    return out;
}

}  // namespace tl
