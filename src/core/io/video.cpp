// Movies through FFmpeg's libraries: a frame-accurate VideoReader and a VideoWriter for H.264,
// ProRes and FFV1 (see video.h for the contract).
//
// The reader never trusts a container's seek to land on the frame asked for. open() reads every
// packet of the video stream once (no decoding) and keeps the sorted presentation times, so frame
// n is the n-th time in that list, and the key frames with their file positions. read(n) seeks
// to the key frame at or before n (by presentation time, which also covers open GOPs: a B-frame
// shown before its key frame belongs to the previous key frame), skips packets until the file
// position of that key frame, and decodes forward until a picture whose time is frame n's comes
// out. Pictures before it are dropped without colour conversion.
//
// Some containers (AVI, raw elementary streams) give no presentation time for some packets; the
// decoder then cannot say which frame a picture is. For those the reader counts instead: frame n
// is the n-th packet in file order, and the pictures after a seek are numbered on from the key
// frame's position. That holds for closed GOPs (raw H.264, MPEG-4 Part 2 without B-frames).
// TODO(open GOPs without times): an AVI of MPEG-4 with B-frames, whose GOPs are open, numbers
// the pictures after a seek wrongly; it would need decoding from the previous key frame.
#include "core/io/video.h"
#include "core/io/atomic_file.h"
#include "core/io/regular_file.h"

#include "core/parallel.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <system_error>
#include <vector>

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/imgutils.h>
#include <libavutil/opt.h>
#include <libavutil/pixdesc.h>
#include <libswscale/swscale.h>
}

namespace tl {

namespace fs = std::filesystem;

namespace {

// FFmpeg's own log would print decoder complaints on stderr, in the middle of a progress bar or
// of the command line's one-line error. It is captured instead: the last error line serves as
// the detail of a message when FFmpeg returned no error code of its own.
std::mutex g_logMutex;
std::string g_lastLog;

void captureLog(void* avcl, int level, const char* fmt, va_list vl) {
    if (level > AV_LOG_ERROR) return;
    char line[512];
    int printPrefix = 0;
    av_log_format_line2(avcl, level, fmt, vl, line, sizeof line, &printPrefix);
    std::string s(line);
    while (!s.empty() && (s.back() == '\n' || s.back() == ' ' || s.back() == '.')) s.pop_back();
    std::lock_guard lock(g_logMutex);
    g_lastLog = std::move(s);
}

void initFfmpeg() {
    static std::once_flag once;
    std::call_once(once, [] {
        av_log_set_level(AV_LOG_ERROR);
        av_log_set_callback(captureLog);
    });
}

std::string lastLog() {
    std::lock_guard lock(g_logMutex);
    return g_lastLog;
}

void clearLog() {
    std::lock_guard lock(g_logMutex);
    g_lastLog.clear();
}

std::string avError(int code) {
    char buf[AV_ERROR_MAX_STRING_SIZE] = {};
    av_strerror(code, buf, sizeof buf);
    return buf;
}

constexpr int64_t kNoTime = AV_NOPTS_VALUE;

/// A packet's presentation time, or its decoding time when the container gives none.
int64_t packetTime(const AVPacket* p) { return p->pts != kNoTime ? p->pts : p->dts; }

int64_t frameTime(const AVFrame* f) { return f->pts != kNoTime ? f->pts : f->best_effort_timestamp; }

/// The time to ask the container to seek to for a packet: at or before both of its times.
int64_t seekTime(const AVPacket* p) {
    if (p->pts == kNoTime) return p->dts;
    if (p->dts == kNoTime) return p->pts;
    return std::min(p->pts, p->dts);
}

/// swscale's colour matrix for a frame's tag; untagged video follows the usual convention
/// (BT.709 from 720 lines up, BT.601 below).
/// An enum field of an FFmpeg struct as the int it holds. Some decoders copy a bitstream's value
/// unchecked (a colour space of 34, past AVCOL_SPC_NB), and loading such a value as the C++
/// enum is undefined behaviour; its bytes read as an int are not.
template <class Enum>
int storedInt(const Enum& field) {
    static_assert(sizeof(Enum) == sizeof(int));
    int v = 0;
    std::memcpy(&v, &field, sizeof v);
    return v;
}

int swsColorspace(int cs, int height) {
    switch (cs) {
        case AVCOL_SPC_BT709: return SWS_CS_ITU709;
        case AVCOL_SPC_BT470BG:
        case AVCOL_SPC_SMPTE170M: return SWS_CS_ITU601;
        case AVCOL_SPC_SMPTE240M: return SWS_CS_SMPTE240M;
        case AVCOL_SPC_FCC: return SWS_CS_FCC;
        case AVCOL_SPC_BT2020_NCL:
        case AVCOL_SPC_BT2020_CL: return SWS_CS_BT2020;
        default: return height >= 720 ? SWS_CS_ITU709 : SWS_CS_ITU601;
    }
}

bool isFullRangeYuvj(AVPixelFormat f) {
    return f == AV_PIX_FMT_YUVJ420P || f == AV_PIX_FMT_YUVJ422P || f == AV_PIX_FMT_YUVJ444P ||
           f == AV_PIX_FMT_YUVJ440P || f == AV_PIX_FMT_YUVJ411P;
}

/// The packed RGB(A) layout swscale writes or reads for an image of this type and channel count.
AVPixelFormat packedFormat(PixelType type, int channels) {
    bool alpha = channels == 4;
    if (type == PixelType::U8) return alpha ? AV_PIX_FMT_RGBA : AV_PIX_FMT_RGB24;
    return alpha ? AV_PIX_FMT_RGBA64 : AV_PIX_FMT_RGB48;
}

// Encoding: accurate rounding and full chroma, the encoder's time dwarfs it. Decoding to 8 bits:
// swscale's SIMD path (measured 1.3 ms per 1080p frame against 60 ms with SWS_ACCURATE_RND),
// within a code value or two. Deeper sources have no such path; convertDeepYuv handles them.
constexpr int kSwsFlags = SWS_BICUBIC | SWS_ACCURATE_RND | SWS_FULL_CHR_H_INT | SWS_FULL_CHR_H_INP;
constexpr int kSwsReadFlags = SWS_BICUBIC;

/// Luma weights (Kr, Kb) of a swscale colour matrix.
void lumaWeights(int swsCs, float& kr, float& kb) {
    switch (swsCs) {
        case SWS_CS_ITU709: kr = 0.2126f; kb = 0.0722f; return;
        case SWS_CS_FCC: kr = 0.30f; kb = 0.11f; return;
        case SWS_CS_SMPTE240M: kr = 0.212f; kb = 0.087f; return;
        case SWS_CS_BT2020: kr = 0.2627f; kb = 0.0593f; return;
        default: kr = 0.299f; kb = 0.114f; return;
    }
}

/// True for planar little-endian Y'CbCr(A) of 9–16 bits with 4:2:0, 4:2:2 or 4:4:4 chroma: what
/// 10-bit cameras and ProRes deliver, and what convertDeepYuv handles.
bool isDeepPlanarYuv(AVPixelFormat f) {
    const AVPixFmtDescriptor* d = av_pix_fmt_desc_get(f);
    if (!d || d->nb_components < 3) return false;
    if ((d->flags & (AV_PIX_FMT_FLAG_RGB | AV_PIX_FMT_FLAG_PAL | AV_PIX_FMT_FLAG_BE | AV_PIX_FMT_FLAG_FLOAT)) ||
        !(d->flags & AV_PIX_FMT_FLAG_PLANAR))
        return false;
    if (d->log2_chroma_w > 1 || d->log2_chroma_h > 1) return false;
    const int depth = d->comp[0].depth;
    if (depth <= 8 || depth > 16) return false;
    for (int i = 0; i < d->nb_components; ++i) {
        const AVComponentDescriptor& c = d->comp[i];
        if (c.plane != i || c.step != 2 || c.offset != 0 || c.shift != 0 || c.depth != depth) return false;
    }
    return true;
}

/// Y'CbCr → R'G'B' u16 (0…65535) for isDeepPlanarYuv frames of the destination's size, in float,
/// rows in parallel. Chroma is interpolated linearly, centred between the luma samples it covers:
/// that is what swscale assumes and produces whatever the stream's siting tag says (x264 files
/// from FFmpeg are tagged "left" but carry swscale's centred chroma), so frames agree with the
/// 8-bit path and with FFmpeg's tools.
void convertDeepYuv(const AVFrame* f, int swsCs, bool fullRange, ImageView dst) {
    const AVPixFmtDescriptor* d = av_pix_fmt_desc_get(static_cast<AVPixelFormat>(f->format));
    const int depth = d->comp[0].depth;
    const int sx = d->log2_chroma_w, sy = d->log2_chroma_h;
    const bool srcAlpha = d->nb_components == 4;
    const int w = dst.width(), h = dst.height(), ch = dst.channels();
    const int cw = AV_CEIL_RSHIFT(w, sx), chh = AV_CEIL_RSHIFT(h, sy);

    const float maxCode = static_cast<float>((1 << depth) - 1);
    const float unit = static_cast<float>(1 << (depth - 8));
    const float yOff = fullRange ? 0.f : 16.f * unit;
    const float yScale = fullRange ? 1.f / maxCode : 1.f / (219.f * unit);
    const float cOff = static_cast<float>(1 << (depth - 1));
    const float cScale = fullRange ? 1.f / maxCode : 1.f / (224.f * unit);
    float kr, kb;
    lumaWeights(swsCs, kr, kb);
    const float kg = 1.f - kr - kb;
    const float crToR = 2.f * (1.f - kr), cbToB = 2.f * (1.f - kb);
    const float cbToG = -2.f * kb * (1.f - kb) / kg, crToG = -2.f * kr * (1.f - kr) / kg;
    const float out = 65535.f;
    const float alphaScale = out / maxCode;

    auto plane = [f](int p, int y) {
        return reinterpret_cast<const std::uint16_t*>(f->data[p] + static_cast<std::ptrdiff_t>(y) * f->linesize[p]);
    };
    parallelFor(h, [&](int y0, int y1) {
        std::vector<float> cb(static_cast<std::size_t>(cw)), cr(static_cast<std::size_t>(cw));
        for (int y = y0; y < y1; ++y) {
            // The two chroma rows around this luma row and their weights.
            int r0 = y, r1 = y;
            float w1 = 0.f;
            if (sy) {
                r0 = y >> 1;
                r1 = (y & 1) ? std::min(r0 + 1, chh - 1) : std::max(r0 - 1, 0);
                w1 = 0.25f;
            }
            const std::uint16_t *cb0 = plane(1, r0), *cb1 = plane(1, r1), *cr0 = plane(2, r0), *cr1 = plane(2, r1);
            for (int x = 0; x < cw; ++x) {
                cb[x] = ((1.f - w1) * cb0[x] + w1 * cb1[x] - cOff) * cScale;
                cr[x] = ((1.f - w1) * cr0[x] + w1 * cr1[x] - cOff) * cScale;
            }
            const std::uint16_t* luma = plane(0, y);
            const std::uint16_t* alpha = srcAlpha ? plane(3, y) : nullptr;
            std::uint16_t* o = dst.row<std::uint16_t>(y);
            for (int x = 0; x < w; ++x) {
                float u, v;
                if (sx) {
                    const int k = x >> 1;
                    const int n = (x & 1) ? std::min(k + 1, cw - 1) : std::max(k - 1, 0);
                    u = 0.75f * cb[k] + 0.25f * cb[n];
                    v = 0.75f * cr[k] + 0.25f * cr[n];
                } else {
                    u = cb[x];
                    v = cr[x];
                }
                const float yy = (luma[x] - yOff) * yScale;
                const float rgb[3] = {yy + crToR * v, yy + cbToG * u + crToG * v, yy + cbToB * u};
                for (int c = 0; c < 3; ++c)
                    o[c] = static_cast<std::uint16_t>(std::clamp(rgb[c], 0.f, 1.f) * out + 0.5f);
                if (ch == 4) o[3] = alpha ? static_cast<std::uint16_t>(alpha[x] * alphaScale + 0.5f) : 65535;
                o += ch;
            }
        }
    });
}

struct KeyFrame {
    int64_t pts = kNoTime;  // presentation time (the time frame n is looked up by)
    int64_t dts = kNoTime;
    int64_t seekTs = kNoTime;
    int64_t pos = -1;       // byte position of the packet, to recognise it after a seek
};

}  // namespace

// ---------------------------------------------------------------------------------------------
// VideoReader

struct VideoReader::Impl {
    std::string path;
    ReadLimits limits;
    SourceInfo info;
    std::string id;

    AVFormatContext* fmt = nullptr;
    AVCodecContext* dec = nullptr;
    SwsContext* sws = nullptr;
    AVPacket* pkt = nullptr;
    AVFrame* frame = nullptr;
    int stream = -1;

    std::vector<int64_t> times;   // presentation times, sorted: frame n is times[n]
    std::vector<KeyFrame> keys;   // sorted by presentation time
    bool counting = false;        // times are packet numbers; pictures are numbered as they come
    int nextCount = 0;            // in counting mode, the number of the next picture out

    bool positioned = false;      // the decoder is fed from a key frame and can go forward
    bool draining = false;        // the end of the file was sent to the decoder
    int decoded = -1;             // the last frame the decoder returned (or key − 1 after a seek)
    int decodeError = 0;          // the last error FFmpeg reported since the seek
    // The last picture returned, kept by reference (no copy): reading the same frame again
    // costs a colour conversion, not a seek and a GOP of decoding.
    AVFrame* last = nullptr;
    int lastIndex = -1;

    ~Impl() {
        sws_freeContext(sws);
        av_frame_free(&frame);
        av_frame_free(&last);
        av_packet_free(&pkt);
        avcodec_free_context(&dec);
        avformat_close_input(&fmt);
    }

    Error fail(const std::string& what) const { return Error::badInput(quoted(path) + ": " + what); }

    /// Frame number of a presentation time, or −1 when no frame has it.
    int indexOfTime(int64_t t) const {
        auto it = std::lower_bound(times.begin(), times.end(), t);
        if (it == times.end() || *it != t) return -1;
        return static_cast<int>(it - times.begin());
    }

    /// The first frame number at or after a key frame's time.
    int firstIndexAtKey(int k) const {
        return static_cast<int>(std::lower_bound(times.begin(), times.end(), keys[k].pts) - times.begin());
    }

    /// The last key frame whose time is at or before frame n's (keys[0] is at or before frame 0).
    int keyFor(int n) const {
        auto it = std::upper_bound(keys.begin(), keys.end(), times[n],
                                   [](int64_t t, const KeyFrame& k) { return t < k.pts; });
        return it == keys.begin() ? 0 : static_cast<int>(it - keys.begin()) - 1;
    }

    Status scan();
    Status seek(int k, int target);
    Expected<Image> decodeTo(int n);
    /// The RGB image of `last`, frame n.
    Expected<Image> convertFrame(int n);
};

Status VideoReader::Impl::scan() {
    bool haveFirst = false;
    KeyFrame first;
    int readError = 0;
    int packets = 0;
    std::vector<KeyFrame> keyPackets;  // with `pts` the packet number, for counting mode
    for (;;) {
        int r = av_read_frame(fmt, pkt);
        if (r < 0) {
            if (r != AVERROR_EOF) readError = r;
            break;
        }
        if (pkt->stream_index == stream) {
            KeyFrame entry{pkt->pts, pkt->dts, seekTime(pkt), pkt->pos};
            if (!haveFirst) {
                first = entry;
                haveFirst = true;
            }
            if (pkt->flags & AV_PKT_FLAG_KEY) {
                keys.push_back(entry);
                keyPackets.push_back({packets, pkt->dts, seekTime(pkt), pkt->pos});
            }
            // Packets an edit list cuts away are decoded (later frames may need them) but never shown.
            if (!(pkt->flags & AV_PKT_FLAG_DISCARD)) {
                if (pkt->pts == kNoTime) counting = true;
                times.push_back(pkt->pts);
            }
            ++packets;
        }
        av_packet_unref(pkt);
    }
    if (times.empty()) {
        if (readError) return fail("FFmpeg could not read any video frame (" + avError(readError) + ").");
        return fail("the movie contains no video frames.");
    }
    std::sort(times.begin(), times.end());
    if (std::adjacent_find(times.begin(), times.end()) != times.end()) counting = true;
    if (counting) {
        times.resize(packets);
        for (int i = 0; i < packets; ++i) times[i] = i;
        keys = std::move(keyPackets);
        first.pts = 0;
    }
    std::stable_sort(keys.begin(), keys.end(), [](const KeyFrame& a, const KeyFrame& b) { return a.pts < b.pts; });
    // Frames shown before the first key frame (or a stream with no key flags at all) are reached
    // by decoding from the first packet of the file.
    if (keys.empty() || keys.front().pts > times.front()) {
        first.pts = std::min(first.pts, times.front());
        keys.insert(keys.begin(), first);
    }
    return {};
}

Status VideoReader::Impl::seek(int k, int target) {
    for (int kk = k; kk >= 0; --kk) {
        const KeyFrame& key = keys[kk];
        // Streams without times (raw H.264) are sought by byte position, where the format allows.
        const bool byBytes = key.seekTs == kNoTime && key.pos >= 0 && !(fmt->iformat->flags & AVFMT_NO_BYTE_SEEK);
        if (byBytes) {
            if (av_seek_frame(fmt, stream, key.pos, AVSEEK_FLAG_BYTE) < 0) continue;
        } else {
            const int64_t ts = key.seekTs != kNoTime ? key.seekTs : 0;
            if (av_seek_frame(fmt, stream, ts, AVSEEK_FLAG_BACKWARD) < 0 &&
                avformat_seek_file(fmt, stream, INT64_MIN, ts, ts, 0) < 0)
                continue;
        }
        avcodec_flush_buffers(dec);
        draining = false;
        decodeError = 0;
        positioned = false;
        // The container may land before the key frame; skip to it. Landing after it means the
        // container's index disagrees with the packets, and an earlier key frame is tried.
        for (;;) {
            int r = av_read_frame(fmt, pkt);
            if (r < 0) break;
            if (pkt->stream_index != stream) {
                av_packet_unref(pkt);
                continue;
            }
            bool isKey = key.pos >= 0 ? pkt->pos == key.pos
                                      : (packetTime(pkt) == key.pts && (pkt->flags & AV_PKT_FLAG_KEY));
            if (isKey) {
                int s = avcodec_send_packet(dec, pkt);
                av_packet_unref(pkt);
                if (s < 0) decodeError = s;
                positioned = true;
                decoded = firstIndexAtKey(kk) - 1;
                nextCount = decoded + 1;
                return {};
            }
            bool past = key.pos >= 0 && pkt->pos >= 0
                            ? pkt->pos > key.pos
                            : (key.dts != kNoTime && pkt->dts != kNoTime && pkt->dts > key.dts);
            av_packet_unref(pkt);
            if (past) break;
        }
    }
    return fail("FFmpeg could not seek to frame " + std::to_string(target) + ".");
}

Expected<Image> VideoReader::Impl::decodeTo(int n) {
    int readError = 0;
    for (;;) {
        int r = avcodec_receive_frame(dec, frame);
        if (r == 0) {
            int idx = counting ? nextCount++ : indexOfTime(frameTime(frame));
            if (idx >= 0) decoded = idx;
            if (idx == n) {
                av_frame_unref(last);
                av_frame_move_ref(last, frame);
                lastIndex = n;
                return convertFrame(n);
            }
            av_frame_unref(frame);
            if (idx > n) {
                std::string why = decodeError ? avError(decodeError) : "the decoder returned no picture for it";
                return fail("FFmpeg could not decode frame " + std::to_string(n) + " (" + why + ").");
            }
            continue;
        }
        if (r == AVERROR(EAGAIN)) {
            int rr = av_read_frame(fmt, pkt);
            if (rr < 0) {
                if (rr != AVERROR_EOF) readError = rr;
                avcodec_send_packet(dec, nullptr);
                draining = true;
                continue;
            }
            if (pkt->stream_index == stream) {
                int s = avcodec_send_packet(dec, pkt);
                // A damaged packet may cost only its own picture; carry on and report it if the
                // frame asked for does not come out.
                if (s < 0 && s != AVERROR(EAGAIN)) decodeError = s;
            }
            av_packet_unref(pkt);
            continue;
        }
        positioned = false;
        std::string why;
        if (r != AVERROR_EOF) why = avError(r);
        else if (decodeError) why = avError(decodeError);
        else if (readError) why = avError(readError);
        else if (std::string log = lastLog(); !log.empty()) why = log;
        else why = "the file ends before it";
        return fail("FFmpeg could not decode frame " + std::to_string(n) + " (" + why + ").");
    }
}

Expected<Image> VideoReader::Impl::convertFrame(int n) {
    const int fw = last->width, fh = last->height;
    if (fw <= 0 || fh <= 0 || static_cast<std::uint64_t>(fw) * fh > limits.maxPixels)
        return fail("frame " + std::to_string(n) + " is " + std::to_string(fw) + "x" + std::to_string(fh) +
                    ", beyond the limit of " + std::to_string(limits.maxPixels) + " pixels.");
    Image img(info.width, info.height, info.channels, info.type);
    const auto f = static_cast<AVPixelFormat>(last->format);
    const bool sameSize = fw == info.width && fh == info.height;
    const bool alpha = info.channels == 4;

    // FFV1's RGB layouts are unpacked by hand: exact, and cheaper than swscale.
    if (sameSize && info.type == PixelType::U8 && (f == AV_PIX_FMT_BGR0 || f == AV_PIX_FMT_BGRA)) {
        for (int y = 0; y < fh; ++y) {
            const std::uint8_t* s = last->data[0] + static_cast<std::ptrdiff_t>(y) * last->linesize[0];
            std::uint8_t* d = img.row<std::uint8_t>(y);
            for (int x = 0; x < fw; ++x, s += 4) {
                *d++ = s[2];
                *d++ = s[1];
                *d++ = s[0];
                if (alpha) *d++ = f == AV_PIX_FMT_BGRA ? s[3] : 255;
            }
        }
        return img;
    }
    if (sameSize && info.type == PixelType::U16 && (f == AV_PIX_FMT_GBRP16 || f == AV_PIX_FMT_GBRAP16)) {
        for (int y = 0; y < fh; ++y) {
            auto plane = [&](int p) {
                return reinterpret_cast<const std::uint16_t*>(last->data[p] +
                                                              static_cast<std::ptrdiff_t>(y) * last->linesize[p]);
            };
            const std::uint16_t *g = plane(0), *b = plane(1), *r = plane(2);
            const std::uint16_t* a = f == AV_PIX_FMT_GBRAP16 ? plane(3) : nullptr;
            std::uint16_t* d = img.row<std::uint16_t>(y);
            for (int x = 0; x < fw; ++x) {
                *d++ = r[x];
                *d++ = g[x];
                *d++ = b[x];
                if (alpha) *d++ = a ? a[x] : 65535;
            }
        }
        return img;
    }

    const bool fullRange = storedInt(last->color_range) == AVCOL_RANGE_JPEG || isFullRangeYuvj(f);
    const int swsCs = swsColorspace(storedInt(last->colorspace), fh);
    if (sameSize && info.type == PixelType::U16 && isDeepPlanarYuv(f)) {
        convertDeepYuv(last, swsCs, fullRange, img.view());
        return img;
    }

    const AVPixelFormat dstFmt = packedFormat(info.type, info.channels);
    const int flags = info.type == PixelType::U8 ? kSwsReadFlags : kSwsFlags;
    sws = sws_getCachedContext(sws, fw, fh, f, info.width, info.height, dstFmt, flags, nullptr, nullptr, nullptr);
    if (!sws)
        return fail(std::string("FFmpeg cannot convert ") + (av_get_pix_fmt_name(f) ? av_get_pix_fmt_name(f) : "?") +
                    " pictures to RGB.");
    const AVPixFmtDescriptor* desc = av_pix_fmt_desc_get(f);
    if (desc && !(desc->flags & AV_PIX_FMT_FLAG_RGB)) {
        sws_setColorspaceDetails(sws, sws_getCoefficients(swsCs), fullRange ? 1 : 0, sws_getCoefficients(SWS_CS_DEFAULT),
                                 1, 0, 1 << 16, 1 << 16);
    }
    uint8_t* dst[4] = {reinterpret_cast<uint8_t*>(img.view().data()), nullptr, nullptr, nullptr};
    int dstStride[4] = {static_cast<int>(img.stride()), 0, 0, 0};
    sws_scale(sws, last->data, last->linesize, 0, fh, dst, dstStride);
    return img;
}

VideoReader::VideoReader(std::unique_ptr<Impl> impl) : m_impl(std::move(impl)) {}
VideoReader::~VideoReader() = default;

Expected<std::unique_ptr<VideoReader>> VideoReader::open(const std::string& path, const ReadLimits& limits) {
    initFfmpeg();
    auto impl = std::make_unique<Impl>();
    impl->path = path;
    impl->limits = limits;
    // Regular files only: FFmpeg would read a device or FIFO without end.
    if (Status s = checkRegularFile(path); !s) return s.error();
    impl->id = mediaIdentity(path);

    clearLog();
    int r = avformat_open_input(&impl->fmt, path.c_str(), nullptr, nullptr);
    if (r < 0) return impl->fail("FFmpeg could not open the file as a movie (" + avError(r) + ").");
    r = avformat_find_stream_info(impl->fmt, nullptr);
    if (r < 0) return impl->fail("FFmpeg could not read the streams of the movie (" + avError(r) + ").");
    const AVCodec* codec = nullptr;
    impl->stream = av_find_best_stream(impl->fmt, AVMEDIA_TYPE_VIDEO, -1, -1, &codec, 0);
    if (impl->stream < 0 || !codec) {
        if (impl->stream == AVERROR_DECODER_NOT_FOUND)
            return impl->fail("this FFmpeg has no decoder for the movie's video codec.");
        return impl->fail("the file contains no video stream.");
    }
    for (unsigned i = 0; i < impl->fmt->nb_streams; ++i)
        if (static_cast<int>(i) != impl->stream) impl->fmt->streams[i]->discard = AVDISCARD_ALL;
    AVStream* st = impl->fmt->streams[impl->stream];
    const AVCodecParameters* par = st->codecpar;
    if (par->width <= 0 || par->height <= 0) return impl->fail("the video stream has no frame size.");
    const std::uint64_t pixels = static_cast<std::uint64_t>(par->width) * par->height;
    if (pixels > limits.maxPixels)
        return impl->fail("the frames are " + std::to_string(par->width) + "x" + std::to_string(par->height) + " (" +
                          std::to_string(pixels) + " pixels), beyond the limit of " +
                          std::to_string(limits.maxPixels) + " pixels.");

    impl->dec = avcodec_alloc_context3(codec);
    impl->pkt = av_packet_alloc();
    impl->frame = av_frame_alloc();
    impl->last = av_frame_alloc();
    if (!impl->dec || !impl->pkt || !impl->frame || !impl->last) return Error::internal(quoted(path) + ": out of memory.");
    r = avcodec_parameters_to_context(impl->dec, par);
    if (r < 0) return impl->fail("FFmpeg could not set up the decoder (" + avError(r) + ").");
    impl->dec->pkt_timebase = st->time_base;
    impl->dec->thread_count = threadCount();  // --threads sets this pool too
    // Frame threads delay the first picture after a seek by one frame per thread; intra-only
    // codecs (ProRes, FFV1, DNxHD) split each frame into slices instead, so a random read costs
    // one decode.
    if (const AVCodecDescriptor* cd = avcodec_descriptor_get(par->codec_id); cd && (cd->props & AV_CODEC_PROP_INTRA_ONLY))
        impl->dec->thread_type = FF_THREAD_SLICE;
    r = avcodec_open2(impl->dec, codec, nullptr);
    if (r < 0) return impl->fail("FFmpeg could not open the " + std::string(codec->name) + " decoder (" + avError(r) + ").");

    if (auto s = impl->scan(); !s) return s.error();

    AVPixelFormat pf = impl->dec->pix_fmt != AV_PIX_FMT_NONE ? impl->dec->pix_fmt
                                                             : static_cast<AVPixelFormat>(par->format);
    const AVPixFmtDescriptor* desc = av_pix_fmt_desc_get(pf);
    if (!desc) return impl->fail("the video stream has an unknown pixel format.");
    SourceInfo& info = impl->info;
    info.width = par->width;
    info.height = par->height;
    info.bitDepth = desc->comp[0].depth;
    info.type = info.bitDepth > 8 ? PixelType::U16 : PixelType::U8;
    info.channels = (desc->flags & AV_PIX_FMT_FLAG_ALPHA) ? 4 : 3;
    info.frameCount = static_cast<int>(impl->times.size());
    AVRational rate = st->avg_frame_rate.num > 0 ? st->avg_frame_rate : st->r_frame_rate;
    if (rate.num > 0 && rate.den > 0) {
        info.fps = av_q2d(rate);
    } else if (impl->times.size() > 1) {
        double span = av_q2d(st->time_base) * static_cast<double>(impl->times.back() - impl->times.front());
        info.fps = span > 0 ? (impl->times.size() - 1) / span : 0.0;
    }
    info.description = std::string(codec->name) + " " + av_get_pix_fmt_name(pf);
    return std::unique_ptr<VideoReader>(new VideoReader(std::move(impl)));
}

const SourceInfo& VideoReader::info() const { return m_impl->info; }
const std::string& VideoReader::id() const { return m_impl->id; }

Expected<Image> VideoReader::read(int index) {
    Impl& m = *m_impl;
    const int count = m.info.frameCount;
    if (index < 0 || index >= count)
        return m.fail("frame " + std::to_string(index) + " is out of range; the movie has " + std::to_string(count) +
                      " frames (0-" + std::to_string(count - 1) + ").");
    if (index == m.lastIndex) return m.convertFrame(index);
    // Going forward through the decoder beats a seek unless a key frame lies past the next
    // frame on the way: from there, decoding costs the same after a seek.
    const int k = m.keyFor(index);
    const bool forward = m.positioned && !m.draining && m.decoded < index && m.decoded + 1 >= m.firstIndexAtKey(k);
    if (!forward) {
        if (auto s = m.seek(k, index); !s) return s.error();
    }
    return m.decodeTo(index);
}

// ---------------------------------------------------------------------------------------------
// VideoWriter

struct VideoWriter::Impl {
    std::string path;
    std::string tmpPath;
    int width = 0;
    int height = 0;
    VideoWriteOptions options;
    VideoCodec codec = VideoCodec::Auto;
    const AVCodec* encoder = nullptr;

    AVFormatContext* oc = nullptr;
    AVCodecContext* enc = nullptr;
    AVStream* st = nullptr;
    AVFrame* frame = nullptr;
    AVPacket* pkt = nullptr;
    SwsContext* sws = nullptr;
    bool started = false;   // encoder open, header written
    bool finished = false;
    int frames = 0;

    ~Impl() {
        sws_freeContext(sws);
        av_frame_free(&frame);
        av_packet_free(&pkt);
        avcodec_free_context(&enc);
        if (oc) {
            if (oc->pb) avio_closep(&oc->pb);
            avformat_free_context(oc);
        }
        if (!finished && !tmpPath.empty()) {
            std::error_code ec;
            fs::remove(tmpPath, ec);
        }
    }

    Error fail(const std::string& what) const { return Error::badInput(quoted(path) + ": " + what); }
    Error ffFail(const std::string& what, int code) const {
        return fail("FFmpeg could not " + what + " (" + avError(code) + ").");
    }

    Status start(ConstImageView first);
    Status pack(ConstImageView src);
    Status drain();
};

Status VideoWriter::Impl::start(ConstImageView first) {
    const AVRational rate = av_d2q(options.fps, 100000);
    enc = avcodec_alloc_context3(encoder);
    frame = av_frame_alloc();
    pkt = av_packet_alloc();
    if (!enc || !frame || !pkt) return Error::internal(quoted(path) + ": out of memory.");
    enc->width = width;
    enc->height = height;
    enc->time_base = av_inv_q(rate);
    enc->framerate = rate;
    enc->sample_aspect_ratio = AVRational{1, 1};
    enc->thread_count = threadCount();
    const bool alpha = first.channels() == 4;
    const bool deep = first.type() != PixelType::U8;
    switch (codec) {
        case VideoCodec::H264:
            enc->pix_fmt = options.chroma444 ? AV_PIX_FMT_YUV444P : AV_PIX_FMT_YUV420P;
            // A key frame every two seconds keeps scrubbing in an editor quick.
            enc->gop_size = std::max(1, static_cast<int>(std::lround(2 * options.fps)));
            av_opt_set(enc->priv_data, "preset", "medium", 0);
            av_opt_set_int(enc->priv_data, "crf", std::clamp(options.crf, 0, 51), 0);
            break;
        case VideoCodec::ProRes:
            // 4444 keeps an alpha channel; everything else is 422 HQ.
            enc->pix_fmt = alpha ? AV_PIX_FMT_YUVA444P10LE : AV_PIX_FMT_YUV422P10LE;
            av_opt_set(enc->priv_data, "profile", alpha ? "4444" : "hq", 0);
            av_opt_set(enc->priv_data, "vendor", "apl0", 0);
            break;
        case VideoCodec::FFV1:
            enc->pix_fmt = deep ? (alpha ? AV_PIX_FMT_GBRAP16LE : AV_PIX_FMT_GBRP16LE)
                                : (alpha ? AV_PIX_FMT_BGRA : AV_PIX_FMT_BGR0);
            enc->gop_size = 1;  // every frame a key frame: random access costs one decode
            enc->level = 3;
            av_opt_set_int(enc->priv_data, "slicecrc", 1, 0);
            break;
        case VideoCodec::Auto: break;
    }
    if (codec != VideoCodec::FFV1) {
        enc->color_range = AVCOL_RANGE_MPEG;
        enc->colorspace = AVCOL_SPC_BT709;
        enc->color_primaries = AVCOL_PRI_BT709;
        enc->color_trc = AVCOL_TRC_BT709;
    }
    if (oc->oformat->flags & AVFMT_GLOBALHEADER) enc->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
    int r = avcodec_open2(enc, encoder, nullptr);
    if (r < 0) return ffFail(std::string("open the ") + encoder->name + " encoder", r);

    st = avformat_new_stream(oc, nullptr);
    if (!st) return Error::internal(quoted(path) + ": out of memory.");
    r = avcodec_parameters_from_context(st->codecpar, enc);
    if (r < 0) return ffFail("set up the video stream", r);
    st->time_base = enc->time_base;
    st->avg_frame_rate = rate;
    st->r_frame_rate = rate;

    frame->format = enc->pix_fmt;
    frame->width = width;
    frame->height = height;
    // prores_ks writes the colour tags of each frame into its header, not the codec's.
    frame->color_range = enc->color_range;
    frame->colorspace = enc->colorspace;
    frame->color_primaries = enc->color_primaries;
    frame->color_trc = enc->color_trc;
    r = av_frame_get_buffer(frame, 0);
    if (r < 0) return ffFail("allocate a frame", r);

    AVDictionary* muxOptions = nullptr;
    // The index at the front lets players (and a partly copied file) start without the end.
    // write_colr: the container says BT.709 too, for players that look only there.
    if (codec != VideoCodec::FFV1) av_dict_set(&muxOptions, "movflags", "+faststart+write_colr", 0);
    r = avformat_write_header(oc, &muxOptions);
    av_dict_free(&muxOptions);
    if (r < 0) return ffFail("write the movie header", r);
    started = true;
    return {};
}

Status VideoWriter::Impl::pack(ConstImageView src) {
    int r = av_frame_make_writable(frame);
    if (r < 0) return ffFail("allocate a frame", r);
    const auto f = static_cast<AVPixelFormat>(frame->format);
    const bool srcAlpha = src.channels() == 4;
    const int ch = src.channels();
    if (f == AV_PIX_FMT_BGR0 || f == AV_PIX_FMT_BGRA) {
        Image tmp;
        if (src.type() != PixelType::U8) {
            tmp = convert(src, PixelType::U8);
            src = tmp.view();
        }
        for (int y = 0; y < height; ++y) {
            const std::uint8_t* s = src.row<std::uint8_t>(y);
            std::uint8_t* d = frame->data[0] + static_cast<std::ptrdiff_t>(y) * frame->linesize[0];
            for (int x = 0; x < width; ++x, s += ch, d += 4) {
                d[0] = s[2];
                d[1] = s[1];
                d[2] = s[0];
                d[3] = srcAlpha ? s[3] : 255;
            }
        }
        return {};
    }
    if (f == AV_PIX_FMT_GBRP16LE || f == AV_PIX_FMT_GBRAP16LE) {
        Image tmp;
        if (src.type() != PixelType::U16) {
            tmp = convert(src, PixelType::U16);
            src = tmp.view();
        }
        const bool dstAlpha = f == AV_PIX_FMT_GBRAP16LE;
        for (int y = 0; y < height; ++y) {
            const std::uint16_t* s = src.row<std::uint16_t>(y);
            auto plane = [&](int p) {
                return reinterpret_cast<std::uint16_t*>(frame->data[p] + static_cast<std::ptrdiff_t>(y) * frame->linesize[p]);
            };
            std::uint16_t *g = plane(0), *b = plane(1), *rr = plane(2);
            std::uint16_t* a = dstAlpha ? plane(3) : nullptr;
            for (int x = 0; x < width; ++x, s += ch) {
                rr[x] = s[0];
                g[x] = s[1];
                b[x] = s[2];
                if (a) a[x] = srcAlpha ? s[3] : 65535;
            }
        }
        return {};
    }
    // YUV targets go through swscale: full-range RGB in, BT.709 video range out.
    Image tmp;
    if (src.type() == PixelType::Float || src.type() == PixelType::Half) {
        tmp = convert(src, PixelType::U16);
        src = tmp.view();
    }
    const AVPixelFormat srcFmt = packedFormat(src.type(), ch);
    sws = sws_getCachedContext(sws, width, height, srcFmt, width, height, f, kSwsFlags, nullptr, nullptr, nullptr);
    if (!sws) return Error::internal(quoted(path) + ": FFmpeg cannot convert RGB to " + av_get_pix_fmt_name(f) + ".");
    sws_setColorspaceDetails(sws, sws_getCoefficients(SWS_CS_DEFAULT), 1, sws_getCoefficients(SWS_CS_ITU709), 0, 0,
                             1 << 16, 1 << 16);
    const uint8_t* in[4] = {reinterpret_cast<const uint8_t*>(src.data()), nullptr, nullptr, nullptr};
    int inStride[4] = {static_cast<int>(src.stride()), 0, 0, 0};
    sws_scale(sws, in, inStride, 0, height, frame->data, frame->linesize);
    return {};
}

Status VideoWriter::Impl::drain() {
    for (;;) {
        int r = avcodec_receive_packet(enc, pkt);
        if (r == AVERROR(EAGAIN) || r == AVERROR_EOF) return {};
        if (r < 0) return ffFail("encode frame " + std::to_string(frames), r);
        av_packet_rescale_ts(pkt, enc->time_base, st->time_base);
        pkt->stream_index = st->index;
        r = av_interleaved_write_frame(oc, pkt);
        av_packet_unref(pkt);
        if (r < 0) return ffFail("write the movie", r);
    }
}

VideoWriter::VideoWriter(std::unique_ptr<Impl> impl) : m_impl(std::move(impl)) {}
VideoWriter::~VideoWriter() = default;

Expected<std::unique_ptr<VideoWriter>> VideoWriter::create(const std::string& path, int width, int height,
                                                           const VideoWriteOptions& options) {
    initFfmpeg();
    auto impl = std::make_unique<Impl>();
    impl->path = path;
    impl->width = width;
    impl->height = height;
    impl->options = options;
    if (width <= 0 || height <= 0)
        return Error::usage(quoted(path) + ": a movie needs a positive frame size, not " + std::to_string(width) + "x" +
                            std::to_string(height) + ".");
    if (!(options.fps > 0.0) || !std::isfinite(options.fps))
        return Error::usage(quoted(path) + ": the frame rate must be positive.");

    const fs::path target(path);
    std::string ext = target.extension().string();
    std::string lower = ext;
    std::transform(lower.begin(), lower.end(), lower.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    VideoCodec codec = options.codec;
    if (codec == VideoCodec::Auto) {
        if (lower == ".mp4" || lower == ".m4v") codec = VideoCodec::H264;
        else if (lower == ".mov") codec = VideoCodec::ProRes;
        else if (lower == ".mkv") codec = VideoCodec::FFV1;
        else
            return Error::usage(quoted(path) + ": timelight writes movies as .mp4 (H.264), .mov (ProRes) or "
                                               ".mkv (FFV1), not \"" + ext + "\".");
    }
    impl->codec = codec;
    if (codec == VideoCodec::H264 && !options.chroma444 && (width % 2 || height % 2))
        return Error::usage(quoted(path) + ": H.264 4:2:0 needs an even frame size, not " + std::to_string(width) +
                            "x" + std::to_string(height) + " (use 4:4:4).");
    if (codec == VideoCodec::ProRes && width % 2)
        return Error::usage(quoted(path) + ": ProRes 4:2:2 needs an even frame width, not " + std::to_string(width) + ".");
    const char* encoderName = codec == VideoCodec::H264 ? "libx264" : codec == VideoCodec::ProRes ? "prores_ks" : "ffv1";
    impl->encoder = avcodec_find_encoder_by_name(encoderName);
    if (!impl->encoder)
        return Error::internal(quoted(path) + ": this FFmpeg has no " + std::string(encoderName) + " encoder.");

    fs::path dir = target.parent_path();
    std::error_code ec;
    if (!dir.empty() && !fs::is_directory(dir, ec))
        return impl->fail("the folder " + quoted(dir.string()) + " does not exist.");
    // The temporary name keeps the real extension last, so FFmpeg picks the right muxer.
    if (ext.empty()) ext = codec == VideoCodec::H264 ? ".mp4" : codec == VideoCodec::ProRes ? ".mov" : ".mkv";
    impl->tmpPath = (dir / ("." + target.stem().string() + ".tmp-" + std::to_string(getpid()) + ext)).string();

    int r = avformat_alloc_output_context2(&impl->oc, nullptr, nullptr, impl->tmpPath.c_str());
    if (r < 0 || !impl->oc) {
        impl->tmpPath.clear();
        return impl->ffFail("choose a container for the file", r < 0 ? r : AVERROR_MUXER_NOT_FOUND);
    }
    r = avio_open(&impl->oc->pb, impl->tmpPath.c_str(), AVIO_FLAG_WRITE);
    if (r < 0) {
        impl->tmpPath.clear();
        return impl->ffFail("create the file", r);
    }
    return std::unique_ptr<VideoWriter>(new VideoWriter(std::move(impl)));
}

Status VideoWriter::write(ConstImageView frame) {
    Impl& m = *m_impl;
    if (m.finished) return Error::usage(quoted(m.path) + ": the movie is already finished.");
    if (frame.width() != m.width || frame.height() != m.height)
        return Error::usage(quoted(m.path) + ": frame " + std::to_string(m.frames) + " is " +
                            std::to_string(frame.width()) + "x" + std::to_string(frame.height()) + "; the movie is " +
                            std::to_string(m.width) + "x" + std::to_string(m.height) + ".");
    if (frame.channels() != 3 && frame.channels() != 4)
        return Error::usage(quoted(m.path) + ": frame " + std::to_string(m.frames) + " has " +
                            std::to_string(frame.channels()) + " channels; a movie takes RGB or RGBA.");
    if (!m.started) {
        if (auto s = m.start(frame); !s) return s;
    }
    if (auto s = m.pack(frame); !s) return s;
    m.frame->pts = m.frames;
    int r = avcodec_send_frame(m.enc, m.frame);
    if (r < 0) return m.ffFail("encode frame " + std::to_string(m.frames), r);
    ++m.frames;
    return m.drain();
}

Status VideoWriter::finish() {
    Impl& m = *m_impl;
    if (m.finished) return {};
    if (!m.started || m.frames == 0) return m.fail("no frames were written to the movie.");
    int r = avcodec_send_frame(m.enc, nullptr);
    if (r < 0) return m.ffFail("flush the encoder", r);
    if (auto s = m.drain(); !s) return s;
    r = av_write_trailer(m.oc);
    if (r < 0) return m.ffFail("finish the movie", r);
    // avio_close does not return the error of a failed buffered write (a full disk): flush, ask
    // the context, then close.
    avio_flush(m.oc->pb);
    if (m.oc->pb->error < 0) return m.ffFail("write the movie", m.oc->pb->error);
    r = avio_closep(&m.oc->pb);
    if (r < 0) return m.ffFail("close the movie", r);
    // fsync, rename into place, fsync the folder; on failure the temporary is removed.
    if (Status s = commitTemporary(m.tmpPath, m.path); !s) return s;
    m.tmpPath.clear();
    m.finished = true;
    return {};
}

int VideoWriter::framesWritten() const { return m_impl->frames; }

Status writeVideo(const std::string& path, FrameSource& source, const VideoWriteOptions& options, Progress& progress) {
    const SourceInfo& info = source.info();
    auto writer = VideoWriter::create(path, info.width, info.height, options);
    if (!writer) return writer.error();
    const int n = info.frameCount;
    const std::string stage = "Writing " + fs::path(path).filename().string();
    for (int i = 0; i < n; ++i) {
        if (!progress.step(stage, i, n)) return Error::cancelled();
        auto frame = source.read(i);
        if (!frame) return frame.error();
        if (auto s = (*writer)->write(*frame); !s) return s;
    }
    if (!progress.step(stage, n, n)) return Error::cancelled();
    return (*writer)->finish();
}

}  // namespace tl
