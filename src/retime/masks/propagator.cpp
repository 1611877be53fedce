#include "retime/masks/propagator.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <optional>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/imgproc/detail/gcgraph.hpp>
#include <opencv2/tracking.hpp>
#include <opencv2/ximgproc.hpp>
#include <zstd.h>

#include "core/color/transfer.h"

namespace tl::retime {

namespace {

cv::Rect toCv(const PixelRect& r) { return {r.x0, r.y0, r.width(), r.height()}; }

double iou(const cv::Rect& a, const cv::Rect& b) {
    const double inter = (a & b).area();
    const double uni = double(a.area()) + b.area() - inter;
    return uni > 0 ? inter / uni : 0.0;
}

/// Keep the connected components of `bin` (CV_8U 0/1) that touch `seed` (CV_8U 0/1).
void keepComponentsTouching(cv::Mat& bin, const cv::Mat& seed) {
    cv::Mat labels;
    const int n = cv::connectedComponents(bin, labels, 8, CV_32S);
    if (n <= 2) return;
    std::vector<std::uint8_t> keep(n, 0);
    for (int y = 0; y < bin.rows; ++y) {
        const int* l = labels.ptr<int>(y);
        const std::uint8_t* s = seed.ptr<std::uint8_t>(y);
        for (int x = 0; x < bin.cols; ++x)
            if (l[x] > 0 && s[x]) keep[l[x]] = 1;
    }
    for (int y = 0; y < bin.rows; ++y) {
        const int* l = labels.ptr<int>(y);
        std::uint8_t* b = bin.ptr<std::uint8_t>(y);
        for (int x = 0; x < bin.cols; ++x) b[x] = keep[l[x]] ? b[x] : 0;
    }
}

/// The shortest side of the reduced crop the flow runs on (px): DIS's coarsest level must hold
/// its patches (vision/flow.h refuses less).
constexpr double kMinCropSidePx = 48.0;

/// The propagator's state as bytes: little-endian fields, one zstd frame with its checksum.
constexpr std::uint32_t kStateMagic = 0x31535054;  // "TPS1"

class StateWriter {
public:
    StateWriter& u32(std::uint32_t v) { return bytes(&v, sizeof v); }
    StateWriter& bytes(const void* p, std::size_t n) {
        const auto* b = static_cast<const std::uint8_t*>(p);
        m_raw.insert(m_raw.end(), b, b + n);
        return *this;
    }
    StateWriter& floats(const std::vector<float>& v) {
        u32(std::uint32_t(v.size()));
        return bytes(v.data(), v.size() * sizeof(float));
    }
    std::vector<std::uint8_t> compressed() const {
        std::vector<std::uint8_t> out(ZSTD_compressBound(m_raw.size()));
        ZSTD_CCtx* c = ZSTD_createCCtx();
        ZSTD_CCtx_setParameter(c, ZSTD_c_compressionLevel, 1);
        ZSTD_CCtx_setParameter(c, ZSTD_c_checksumFlag, 1);
        const std::size_t n = ZSTD_compress2(c, out.data(), out.size(), m_raw.data(), m_raw.size());
        ZSTD_freeCCtx(c);
        if (ZSTD_isError(n)) return {};
        out.resize(n);
        return out;
    }

private:
    std::vector<std::uint8_t> m_raw;
};

class StateReader {
public:
    /// The bytes of one zstd frame whose checksum holds, at most 1 GiB.
    static std::optional<std::vector<std::uint8_t>> decompress(const std::vector<std::uint8_t>& z) {
        const unsigned long long size = ZSTD_getFrameContentSize(z.data(), z.size());
        if (size == ZSTD_CONTENTSIZE_ERROR || size == ZSTD_CONTENTSIZE_UNKNOWN || size > (1ull << 30)) return std::nullopt;
        std::vector<std::uint8_t> raw(size);
        const std::size_t n = ZSTD_decompress(raw.data(), raw.size(), z.data(), z.size());
        if (ZSTD_isError(n) || n != size) return std::nullopt;
        return raw;
    }
    explicit StateReader(const std::vector<std::uint8_t>& raw) : m_raw(raw) {}
    bool u32(std::uint32_t& v) { return bytes(&v, sizeof v); }
    bool bytes(void* p, std::size_t n) {
        if (n > m_raw.size() - m_at) return false;
        std::memcpy(p, m_raw.data() + m_at, n);
        m_at += n;
        return true;
    }
    bool floats(std::vector<float>& v) {
        std::uint32_t n = 0;
        if (!u32(n) || n > (m_raw.size() - m_at) / sizeof(float)) return false;
        v.resize(n);
        return bytes(v.data(), n * sizeof(float));
    }
    bool atEnd() const { return m_at == m_raw.size(); }

private:
    const std::vector<std::uint8_t>& m_raw;
    std::size_t m_at = 0;
};

class FlowPropagator final : public MaskPropagator {
public:
    explicit FlowPropagator(const PropagationParams& p) : m_p(p) {}

    Status start(ConstImageView frame, ConstImageView mask) override {
        if (frame.channels() < 3) return Error::badInput("retime: a propagated frame needs 3 or 4 channels.");
        auto grey = vision::flowGrey(frame);
        if (!grey) return grey.error();
        m_grey = toMat(grey->view()).clone();
        m_colour = srgbBgr8(frame);
        m_mask = toMat(mask).clone();
        learnColours(m_colour, m_mask, 1.0f);
        m_width = frame.width();
        m_height = frame.height();
        startTracker();
        return {};
    }

    void correct(ConstImageView mask) override {
        m_mask = toMat(mask).clone();
        startTracker();
    }

    int reanchorCount() const override { return m_reanchors; }

    std::vector<std::uint8_t> saveState() const override {
        if (m_p.tracker || m_mask.empty()) return {};
        // The previous frame's grey and colour come back from the frame itself; what the frames
        // taught (the tight mask, the colour models) is kept.
        StateWriter w;
        w.u32(kStateMagic).u32(std::uint32_t(m_width)).u32(std::uint32_t(m_height));
        w.bytes(m_mask.data, m_mask.total());
        w.floats(m_fgHist).floats(m_bgHist);
        w.u32(std::uint32_t(m_fgStrip.size()));
        for (std::size_t i = 0; i < m_fgStrip.size(); ++i) w.floats(m_fgStrip[i]).floats(m_bgStrip[i]);
        return w.compressed();
    }

    Status restoreState(ConstImageView frame, const std::vector<std::uint8_t>& state) override {
        if (m_p.tracker) return Error::badInput("retime: a propagation with the tracker cannot be resumed.");
        const auto bad = [] { return Error::badInput("retime: the saved propagation state is damaged."); };
        auto raw = StateReader::decompress(state);
        if (!raw) return bad();
        StateReader r(*raw);
        std::uint32_t magic = 0, w = 0, h = 0, strips = 0;
        if (!r.u32(magic) || magic != kStateMagic || !r.u32(w) || !r.u32(h)) return bad();
        if (int(w) != frame.width() || int(h) != frame.height()) return bad();
        cv::Mat mask(int(h), int(w), CV_8U);
        std::vector<float> fg, bg;
        if (!r.bytes(mask.data, mask.total()) || !r.floats(fg) || !r.floats(bg) || !r.u32(strips) || strips > 64)
            return bad();
        std::vector<std::vector<float>> fgStrip(strips), bgStrip(strips);
        for (std::uint32_t i = 0; i < strips; ++i)
            if (!r.floats(fgStrip[i]) || !r.floats(bgStrip[i])) return bad();
        if (!r.atEnd()) return bad();
        auto grey = vision::flowGrey(frame);
        if (!grey) return grey.error();
        m_grey = toMat(grey->view()).clone();
        m_colour = srgbBgr8(frame);
        m_mask = mask;
        m_width = int(w);
        m_height = int(h);
        m_fgHist = std::move(fg);
        m_bgHist = std::move(bg);
        m_fgStrip = std::move(fgStrip);
        m_bgStrip = std::move(bgStrip);
        return {};
    }

    Expected<Image> next(ConstImageView frame, Progress& progress) override {
        if (frame.width() != m_width || frame.height() != m_height)
            return Error::badInput("retime: the clip's frames change size.");
        auto greyImg = vision::flowGrey(frame);
        if (!greyImg) return greyImg.error();
        cv::Mat grey = toMat(greyImg->view()).clone();
        cv::Mat colour = srgbBgr8(frame);

        Image out(m_width, m_height, 1, PixelType::U8);
        cv::Mat outMat = toMat(out.view());
        const PixelRect prevBox = maskBounds(viewOf(static_cast<const cv::Mat&>(m_mask)));
        if (prevBox.empty()) {  // the object has left: nothing to propagate
            m_grey = grey;
            m_colour = colour;
            m_mask = outMat.clone();
            return out;
        }

        // The tracker's view of where the object went.
        cv::Rect trackBox;
        bool tracked = false;
        if (m_tracker) {
            cv::Mat small;
            cv::resize(colour, small, cv::Size(), m_trackScale, m_trackScale, cv::INTER_AREA);
            cv::Rect r;
            tracked = m_tracker->update(small, r);
            if (tracked)
                trackBox = cv::Rect(int(std::lround(r.x / m_trackScale)), int(std::lround(r.y / m_trackScale)),
                                    int(std::lround(r.width / m_trackScale)), int(std::lround(r.height / m_trackScale))) &
                           cv::Rect(0, 0, m_width, m_height);
            tracked = tracked && trackBox.area() > 0;
        }

        cv::Rect crop = toCv(prevBox);
        if (tracked) crop |= trackBox;
        crop = cv::Rect(crop.x - m_p.marginPx, crop.y - m_p.marginPx, crop.width + 2 * m_p.marginPx,
                        crop.height + 2 * m_p.marginPx) &
               cv::Rect(0, 0, m_width, m_height);
        const double s = std::min(1.0, double(m_p.workSidePx) / std::max(crop.width, crop.height));
        // The flow needs a few patches across: a thin crop (a long thin stroke fed back, an
        // object reduced to a line) grows across, inside the frame.
        const int minSide = std::min(int(std::ceil(kMinCropSidePx / s)), std::min(m_width, m_height));
        if (crop.width < minSide) {
            crop.x = std::clamp(crop.x - (minSide - crop.width) / 2, 0, m_width - minSide);
            crop.width = minSide;
        }
        if (crop.height < minSide) {
            crop.y = std::clamp(crop.y - (minSide - crop.height) / 2, 0, m_height - minSide);
            crop.height = minSide;
        }
        const cv::Size ss(std::max(8, int(std::lround(crop.width * s))), std::max(8, int(std::lround(crop.height * s))));
        const double sx = double(ss.width) / crop.width, sy = double(ss.height) / crop.height;

        cv::Mat g0, g1, c1, m0;
        cv::resize(m_grey(crop), g0, ss, 0, 0, cv::INTER_AREA);
        cv::resize(grey(crop), g1, ss, 0, 0, cv::INTER_AREA);
        cv::resize(colour(crop), c1, ss, 0, 0, cv::INTER_AREA);
        cv::Mat c0;
        cv::resize(m_colour(crop), c0, ss, 0, 0, cv::INTER_AREA);
        cv::Mat prevCropF;
        m_mask(crop).convertTo(prevCropF, CV_32F, 1.0 / 255.0);
        cv::resize(prevCropF, m0, ss, 0, 0, cv::INTER_AREA);

        vision::DisFlowParams fp;
        fp.preset = m_p.flowPreset;
        fp.boundaryRadiusPx = std::max(0, int(std::lround(m_p.flowBoundaryPx * s)));
        auto backward = vision::computeFlow(viewOf(static_cast<const cv::Mat&>(g1)), viewOf(static_cast<const cv::Mat&>(g0)), fp);
        if (!backward) return backward.error();
        auto forward = vision::computeFlow(viewOf(static_cast<const cv::Mat&>(g0)), viewOf(static_cast<const cv::Mat&>(g1)), fp);
        if (!forward) return forward.error();
        if (!progress.step("mask propagation", 0.5, 1.0)) return Error::cancelled();
        Image err = vision::consistencyError(backward->view(), forward->view());
        Image warped = vision::warp(viewOf(static_cast<const cv::Mat&>(m0)), backward->view());
        cv::Mat W = toMat(warped.view());
        cv::Mat E = toMat(err.view());

        if (m_p.dropRevealed) {
            // Pixels of this frame the previous one did not see (the check fails) are mostly
            // background the object uncovers: the warp would drag the object's label over them.
            const float check = float(m_p.flowCheckPx * s);
            for (int y = 0; y < W.rows; ++y) {
                float* w = W.ptr<float>(y);
                const float* e = E.ptr<float>(y);
                for (int x = 0; x < W.cols; ++x)
                    if (!(e[x] <= check)) w[x] = 0.0f;
            }
        }
        if (m_p.growPx > 0) {  // counter the slow erosion a smoothness term gives a mask propagated for long
            const int r = std::max(1, int(std::lround(m_p.growPx * s)));
            cv::dilate(W, W, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * r + 1, 2 * r + 1)));
        }
        cv::Mat fgBin = W >= 0.5f;  // 255 / 0
        Image result;
        cv::Mat bin;  // CV_8U 0/1 at the reduced size
        cv::Mat hybridExtra;
        if (cv::countNonZero(fgBin) < 16) {
            bin = cv::Mat::zeros(ss, CV_8U);
        } else if (m_p.boxGrabCut) {
            auto b = boxSegment(c1, fgBin, E, s, progress);
            if (!b) return b.error();
            bin = *b;
        } else {
            if (m_p.localBackground) learnLocalBackground(c1, fgBin, s);
            bin = refineBand(c1, c0, W, fgBin, E, toMat(backward->view()), s);
            if (m_p.hybridReachPx > 0) {
                // The band cut is the state carried to the next frame; the output adds what GrabCut
                // in the box finds within reach of it (the parts the band cut is losing).
                auto b = boxSegment(c1, fgBin, E, s, progress);
                if (!b) return b.error();
                cv::Mat reach;
                const int rr = std::max(1, int(std::lround(m_p.hybridReachPx * s)));
                cv::dilate(bin, reach, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * rr + 1, 2 * rr + 1)));
                hybridExtra = (*b & reach);
            }
        }

        // Back to full size on the crop, edges snapped to the full-resolution colour.
        cv::Mat up;
        cv::Mat binF;
        bin.convertTo(binF, CV_32F);
        cv::resize(binF, up, crop.size(), 0, 0, cv::INTER_LINEAR);
        if (s < 0.999) {
            cv::Mat guided;
            cv::ximgproc::guidedFilter(colour(crop), up, guided, std::max(2, int(std::lround(1.5 / std::min(sx, sy)))),
                                       (0.03 * 255) * (0.03 * 255));
            up = guided;
        }
        cv::Mat fullBin = up >= 0.5f;
        fullBin /= 255;
        cv::Mat seed;
        cv::resize(fgBin, seed, crop.size(), 0, 0, cv::INTER_NEAREST);
        seed /= 255;
        keepComponentsTouching(fullBin, seed);
        outMat(crop) = fullBin * 255;
        cv::Mat stateMat;
        if (!hybridExtra.empty()) {
            stateMat = outMat.clone();
            cv::Mat extraF, extraUp;
            hybridExtra.convertTo(extraF, CV_32F);
            cv::resize(extraF, extraUp, crop.size(), 0, 0, cv::INTER_LINEAR);
            cv::Mat extraBin = extraUp >= 0.5f;
            outMat(crop).setTo(255, extraBin);
        }

        // Re-anchor when the tracker and the flow disagree.
        const PixelRect newBox = maskBounds(out.view());
        if (tracked && m_p.tracker) {
            const double overlap = newBox.empty() ? 0.0 : iou(toCv(newBox), trackBox);
            if (overlap < m_p.driftIou) {
                reanchor(colour, W, crop, trackBox, outMat);
                ++m_reanchors;
                m_grey = grey;
                m_colour = colour;
                m_mask = outMat.clone();
                startTracker();
                return out;
            }
        }
        m_grey = grey;
        m_colour = colour;
        m_mask = stateMat.empty() ? outMat.clone() : stateMat;
        if (m_p.colourRate > 0) learnColours(m_colour, m_mask, m_p.colourRate);
        return out;
    }

private:
    /// Colour histograms (16³ bins of sRGB codes) of the object and of the background around it.
    static int colourBin(const std::uint8_t* bgr) { return (bgr[0] >> 4) << 8 | (bgr[1] >> 4) << 4 | (bgr[2] >> 4); }

    /// Learn (rate 1) or update (rate < 1) the histograms from a full-frame mask: the object's
    /// pixels eroded by 2 px, the background within the object's box grown by its own size.
    void learnColours(const cv::Mat& colour, const cv::Mat& mask, float rate) {
        const PixelRect b = maskBounds(viewOf(mask));
        if (b.empty()) return;
        const int gx = std::max(16, b.width() / 2), gy = std::max(16, b.height() / 2);
        const cv::Rect area = cv::Rect(b.x0 - gx, b.y0 - gy, b.width() + 2 * gx, b.height() + 2 * gy) &
                              cv::Rect(0, 0, colour.cols, colour.rows);
        cv::Mat fg, bg;
        cv::erode(mask(area) > 127, fg, cv::Mat(), cv::Point(-1, -1), 2);
        cv::dilate(mask(area) > 127, bg, cv::Mat(), cv::Point(-1, -1), 3);
        std::vector<float> hf(4096, 0.f), hb(4096, 0.f);
        double nf = 0, nb = 0;
        for (int y = 0; y < area.height; ++y) {
            const std::uint8_t* c = colour.ptr<std::uint8_t>(area.y + y) + 3 * area.x;
            const std::uint8_t* f = fg.ptr<std::uint8_t>(y);
            const std::uint8_t* g = bg.ptr<std::uint8_t>(y);
            for (int x = 0; x < area.width; ++x) {
                if (f[x]) { hf[colourBin(c + 3 * x)] += 1; ++nf; }
                else if (!g[x]) { hb[colourBin(c + 3 * x)] += 1; ++nb; }
            }
        }
        if (nf < 50 || nb < 50) return;
        for (int i = 0; i < 4096; ++i) {
            hf[i] = float(hf[i] / nf);
            hb[i] = float(hb[i] / nb);
        }
        if (m_fgHist.empty() || rate >= 1.0f) {
            learnStrips(colour, area, b, fg, bg, hf, hb);
            m_fgHist.assign(4096, 0.f);
            m_bgHist.assign(4096, 0.f);
            rate = 1.0f;
        }
        for (int i = 0; i < 4096; ++i) {
            m_fgHist[i] = (1 - rate) * m_fgHist[i] + rate * hf[i];
            m_bgHist[i] = (1 - rate) * m_bgHist[i] + rate * hb[i];
        }
    }

    /// Histograms per horizontal strip of the object's box (the head against the banner, the
    /// shorts against the wall, the legs against the clay): colours the whole object and the
    /// whole background share are told apart where they meet. Pixels above or below the box
    /// count to the first or last strip; each strip borrows a little from its neighbours, as the
    /// object bends and crouches.
    int stripOf(int y, int y0, int h) const {
        const int k = int(std::floor(double(y - y0) * m_p.colourStrips / std::max(1, h)));
        return std::clamp(k, 0, m_p.colourStrips - 1);
    }
    static void normalizeStrips(std::vector<std::vector<float>>& strips, const std::vector<double>& counts,
                                const std::vector<float>& fallback) {
        const int k = int(strips.size());
        std::vector<std::vector<float>> out(k, std::vector<float>(4096, 0.f));
        for (int i = 0; i < k; ++i) {
            double n = 0;
            std::vector<double> acc(4096, 0.0);
            for (int j = std::max(0, i - 1); j <= std::min(k - 1, i + 1); ++j) {
                const double w = j == i ? 0.6 : 0.2;
                for (int c = 0; c < 4096; ++c) acc[c] += w * strips[j][c];
                n += w * counts[j];
            }
            for (int c = 0; c < 4096; ++c)
                out[i][c] = n >= 30 ? float(0.8 * acc[c] / n + 0.2 * fallback[c]) : fallback[c];
        }
        strips = std::move(out);
    }
    /// The strips from the first frame's pixels (fg / bg as learnColours picks them); a strip
    /// with too few pixels takes the whole object's (background's) histogram `wholeFg` (`wholeBg`).
    void learnStrips(const cv::Mat& colour, const cv::Rect& area, const PixelRect& b, const cv::Mat& fg, const cv::Mat& bg,
                     const std::vector<float>& wholeFg, const std::vector<float>& wholeBg) {
        const int k = m_p.colourStrips;
        if (k <= 1) return;
        m_fgStrip.assign(k, std::vector<float>(4096, 0.f));
        m_bgStrip.assign(k, std::vector<float>(4096, 0.f));
        std::vector<double> nf(k, 0), nb(k, 0);
        for (int y = 0; y < area.height; ++y) {
            const int i = stripOf(area.y + y, b.y0, b.height());
            const std::uint8_t* c = colour.ptr<std::uint8_t>(area.y + y) + 3 * area.x;
            for (int x = 0; x < area.width; ++x) {
                const int bin = colourBin(c + 3 * x);
                if (fg.at<std::uint8_t>(y, x)) { m_fgStrip[i][bin] += 1; ++nf[i]; }
                else if (!bg.at<std::uint8_t>(y, x)) { m_bgStrip[i][bin] += 1; ++nb[i]; }
            }
        }
        normalizeStrips(m_fgStrip, nf, wholeFg);
        normalizeStrips(m_bgStrip, nb, wholeBg);
    }

    /// The background histogram from this frame's ring around the warped mask (between 2 and 5
    /// band widths out): the clay beside the legs, the wall beside the shorts.
    /// (With strips, each strip's background is updated from its part of the same ring.)
    void learnLocalBackground(const cv::Mat& colour, const cv::Mat& fgBin, double s) {
        const int band = std::max(1, int(std::lround(m_p.bandPx * s)));
        cv::Mat inner, outer;
        cv::dilate(fgBin, inner, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(4 * band + 1, 4 * band + 1)));
        cv::dilate(fgBin, outer, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(10 * band + 1, 10 * band + 1)));
        const int k = int(m_bgStrip.size());
        const PixelRect box = maskBounds(viewOf(fgBin));
        std::vector<float> hb(4096, 0.f);
        std::vector<std::vector<float>> hs(k, std::vector<float>(4096, 0.f));
        std::vector<double> ns(k, 0);
        double nb = 0;
        for (int y = 0; y < colour.rows; ++y) {
            const int strip = k > 0 ? stripOf(y, box.y0, box.height()) : 0;
            for (int x = 0; x < colour.cols; ++x)
                if (outer.at<std::uint8_t>(y, x) && !inner.at<std::uint8_t>(y, x)) {
                    const int bin = colourBin(colour.ptr<std::uint8_t>(y) + 3 * x);
                    hb[bin] += 1;
                    ++nb;
                    if (k > 0) { hs[strip][bin] += 1; ++ns[strip]; }
                }
        }
        if (nb < 100 || m_bgHist.empty()) return;
        for (int i = 0; i < 4096; ++i) m_bgHist[i] = 0.5f * m_bgHist[i] + 0.5f * float(hb[i] / nb);
        for (int i = 0; i < k; ++i) {
            if (ns[i] < 30) continue;
            for (int c = 0; c < 4096; ++c) m_bgStrip[i][c] = 0.5f * m_bgStrip[i][c] + 0.5f * float(hs[i][c] / ns[i]);
        }
    }

    /// The background's motion on the reduced crop, from the backward flow outside the warped
    /// mask: one homography (RANSAC) for the whole crop, and a local field (the flow's normalized
    /// convolution) for planes the homography does not fit, such as the banner behind the wall.
    struct BackgroundMotion {
        cv::Mat H;               // this frame's pixel → where the background there was in the previous frame
        cv::Mat weight, u, v;    // local field = (u, v) / weight where weight > 0
        cv::Mat sample;          // CV_8U: the pixels the background was measured on
        cv::Point2d homography(int x, int y) const {
            const double* h = H.ptr<double>();
            const double w = h[6] * x + h[7] * y + h[8];
            return {(h[0] * x + h[1] * y + h[2]) / w, (h[3] * x + h[4] * y + h[5]) / w};
        }
        bool local(int x, int y, cv::Point2d& source) const {
            const float w = weight.at<float>(y, x);
            if (!(w > 1e-3f)) return false;
            source = {x + u.at<float>(y, x) / w, y + v.at<float>(y, x) / w};
            return true;
        }
    };

    bool backgroundMotion(const cv::Mat& backward, const cv::Mat& fgBin, const cv::Mat& distOut, double s,
                          BackgroundMotion& bm) const {
        const float away = float(2 * std::max(2.0, m_p.bandPx * s));  // clear of the object's flow
        bm.sample = (~fgBin) & (distOut > away);
        std::vector<cv::Point2f> from, to;
        for (int y = 0; y < backward.rows; y += 3)
            for (int x = 0; x < backward.cols; x += 3)
                if (bm.sample.at<std::uint8_t>(y, x)) {
                    const cv::Vec2f g = backward.at<cv::Vec2f>(y, x);
                    from.emplace_back(float(x), float(y));
                    to.emplace_back(x + g[0], y + g[1]);
                }
        if (from.size() < 50) return false;
        bm.H = cv::findHomography(from, to, cv::RANSAC, std::max(0.5, 1.0 * s));
        if (bm.H.empty()) return false;
        // The wide blur runs at a quarter of the size: the field is smooth by construction.
        cv::Mat w, ch[2];
        bm.sample.convertTo(w, CV_32F, 1.0 / 255.0);
        cv::split(backward, ch);
        const int q = 4;
        const cv::Size small(std::max(1, backward.cols / q), std::max(1, backward.rows / q));
        const double sigma = std::max(1.0, m_p.motionLocalPx * s / q);
        auto smooth = [&](const cv::Mat& m, cv::Mat& out) {
            cv::Mat d;
            cv::resize(m, d, small, 0, 0, cv::INTER_AREA);
            cv::GaussianBlur(d, d, cv::Size(), sigma);
            cv::resize(d, out, backward.size(), 0, 0, cv::INTER_LINEAR);
        };
        smooth(w, bm.weight);
        smooth(ch[0].mul(w), bm.u);
        smooth(ch[1].mul(w), bm.v);
        return true;
    }

    /// Evidence (nats; > 0 for the object, < 0 for the background) from how pixels move:
    ///  - the flow's residual against the background's motion (the smaller of the homography's
    ///    and the local field's, in full-resolution px): above the background's own 90th
    ///    percentile it speaks for the object, up to 2·motionWeight — the camera's pan makes a
    ///    player stand out even where the flow of a thin fast leg is too poor to carry the mask;
    ///  - a photometric check, pixel-exact where the flow bleeds onto the clay beside a fast leg:
    ///    a pixel whose colour is found where the background's motion says it came from (mean
    ///    absolute difference of sRGB codes below photoTolerance) is background, by up to
    ///    photoWeight, whatever its flow says.
    cv::Mat movementEvidence(const cv::Mat& colour, const cv::Mat& prevColour, const cv::Mat& backward,
                             const cv::Mat& flowError, const cv::Mat& fgBin, const cv::Mat& distOut, double s) const {
        BackgroundMotion bm;
        if (!backgroundMotion(backward, fgBin, distOut, s, bm)) return {};
        cv::Mat evidence(backward.size(), CV_32F, cv::Scalar(0));
        if (m_p.motionWeight > 0) {
            std::vector<float> bgResidual;
            for (int y = 0; y < evidence.rows; ++y)
                for (int x = 0; x < evidence.cols; ++x) {
                    const cv::Vec2f g = backward.at<cv::Vec2f>(y, x);
                    const cv::Point2d q(x + g[0], y + g[1]);
                    double r = cv::norm(q - bm.homography(x, y));
                    cv::Point2d l;
                    if (bm.local(x, y, l)) r = std::min(r, cv::norm(q - l));
                    if (!std::isfinite(r)) r = 0;  // a degenerate homography at this pixel
                    evidence.at<float>(y, x) = float(r / s);
                    if (bm.sample.at<std::uint8_t>(y, x)) bgResidual.push_back(float(r / s));
                }
            auto p90 = bgResidual.begin() + bgResidual.size() * 9 / 10;
            std::nth_element(bgResidual.begin(), p90, bgResidual.end());
            const float r0 = std::max(m_p.motionFloorPx, *p90);
            // Only where the flow is trusted: background the object uncovers has no good flow.
            const float check = float(m_p.flowCheckPx * s);
            for (int y = 0; y < evidence.rows; ++y) {
                float* e = evidence.ptr<float>(y);
                const float* fe = flowError.ptr<float>(y);
                for (int x = 0; x < evidence.cols; ++x)
                    e[x] = fe[x] <= check ? m_p.motionWeight * std::clamp((e[x] - r0) / r0, 0.0f, 2.0f) : 0.0f;
            }
        }
        if (m_p.photoWeight > 0) {
            auto difference = [&](int x, int y, const cv::Point2d& from) {
                if (!(std::abs(from.x) < 1e6 && std::abs(from.y) < 1e6)) return 255.0f;
                const int ix = int(std::floor(from.x)), iy = int(std::floor(from.y));
                if (ix < 0 || iy < 0 || ix + 1 >= prevColour.cols || iy + 1 >= prevColour.rows) return 255.0f;
                const float fx = float(from.x - ix), fy = float(from.y - iy);
                const std::uint8_t* a = prevColour.ptr<std::uint8_t>(iy) + 3 * ix;
                const std::uint8_t* b = prevColour.ptr<std::uint8_t>(iy + 1) + 3 * ix;
                const std::uint8_t* c = colour.ptr<std::uint8_t>(y) + 3 * x;
                float d = 0;
                for (int k = 0; k < 3; ++k)
                    d += std::abs((1 - fy) * ((1 - fx) * a[k] + fx * a[k + 3]) + fy * ((1 - fx) * b[k] + fx * b[k + 3]) - c[k]);
                return d / 3;
            };
            cv::Mat diff(evidence.size(), CV_32F);
            for (int y = 0; y < diff.rows; ++y)
                for (int x = 0; x < diff.cols; ++x) {
                    float d = difference(x, y, bm.homography(x, y));
                    cv::Point2d l;
                    if (bm.local(x, y, l)) d = std::min(d, difference(x, y, l));
                    diff.at<float>(y, x) = d;
                }
            cv::GaussianBlur(diff, diff, cv::Size(), 1.0);  // JPEG noise, sub-pixel misregistration
            const float tau = m_p.photoTolerance;
            for (int y = 0; y < diff.rows; ++y) {
                float* e = evidence.ptr<float>(y);
                const float* d = diff.ptr<float>(y);
                for (int x = 0; x < diff.cols; ++x)
                    if (d[x] < tau) e[x] = -m_p.photoWeight * (1 - d[x] / tau);
            }
        }
        return evidence;
    }

    /// The graph cut of the reduced crop (the header's step 2): nodes in the band around the
    /// warped boundary, within the reach outside it and wherever the flow check fails; data term
    /// colour per strip, the warped mask as a fading prior and the movement evidence; GrabCut's
    /// contrast-sensitive smoothness. Returns 0/1 labels.
    cv::Mat refineBand(const cv::Mat& colour, const cv::Mat& prevColour, const cv::Mat& W, const cv::Mat& fgBin,
                       const cv::Mat& E, const cv::Mat& backward, double s) {
        cv::Mat distIn, distOut, bgBin;
        cv::bitwise_not(fgBin, bgBin);
        cv::distanceTransform(fgBin, distIn, cv::DIST_L2, 3);
        cv::distanceTransform(bgBin, distOut, cv::DIST_L2, 3);
        const float band = float(std::max(1.0, m_p.bandPx * s));
        const float check = float(m_p.flowCheckPx * s);
        const float reach = float(std::max(double(band), m_p.reachPx * s));
        const cv::Mat movement = m_p.motionWeight > 0 || m_p.photoWeight > 0
                                     ? movementEvidence(colour, prevColour, backward, E, fgBin, distOut, s)
                                     : cv::Mat();
        cv::Mat prior;
        cv::GaussianBlur(W, prior, cv::Size(), std::max(0.5, 0.5 * band));
        const int w = W.cols, h = W.rows;
        // -1: fixed background, -2: fixed foreground, else the node index.
        std::vector<int> node(std::size_t(w) * h);
        int nodes = 0;
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                const bool fg = W.at<float>(y, x) >= 0.5f;
                const float e = E.at<float>(y, x);
                const float b = !(e <= check) ? 2.0f * band : band;
                const bool border = x == 0 || y == 0 || x == w - 1 || y == h - 1;
                int& n = node[std::size_t(y) * w + x];
                if (border) n = -1;
                // Inside W, only where the flow is trusted is a pixel deep in the interior sure: an
                // object uncovered behind this one must not stay part of it.
                else if (fg) n = distIn.at<float>(y, x) > b && e <= check ? -2 : nodes++;
                else n = distOut.at<float>(y, x) > std::max(b, reach) ? -1 : nodes++;
            }
        cv::Mat bin(h, w, CV_8U);
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) bin.at<std::uint8_t>(y, x) = node[std::size_t(y) * w + x] == -2 ? 1 : 0;
        if (nodes == 0 || m_fgHist.empty()) {
            for (int y = 0; y < h; ++y)
                for (int x = 0; x < w; ++x) bin.at<std::uint8_t>(y, x) = W.at<float>(y, x) >= 0.5f;
            return bin;
        }
        // β from the mean squared colour difference of neighbours in the crop.
        double sum = 0;
        long count = 0;
        auto diff2 = [&](int x0, int y0, int x1, int y1) {
            const std::uint8_t* a = colour.ptr<std::uint8_t>(y0) + 3 * x0;
            const std::uint8_t* b = colour.ptr<std::uint8_t>(y1) + 3 * x1;
            const double d0 = a[0] - b[0], d1 = a[1] - b[1], d2 = a[2] - b[2];
            return d0 * d0 + d1 * d1 + d2 * d2;
        };
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                if (x + 1 < w) { sum += diff2(x, y, x + 1, y); ++count; }
                if (y + 1 < h) { sum += diff2(x, y, x, y + 1); ++count; }
            }
        const double beta = sum > 0 ? 1.0 / (2.0 * sum / count) : 0.0;
        const double gamma = m_p.smoothness;
        const double priorWeight = m_p.priorWeight;
        cv::detail::GCGraph<double> graph(nodes, 4 * nodes);
        std::vector<double> source(nodes, 0.0), sink(nodes, 0.0);
        const float alpha = 1e-4f;
        const PixelRect box = maskBounds(viewOf(fgBin));
        const bool strips = !m_fgStrip.empty();
        for (int y = 0; y < h; ++y) {
            // Strip interpolation between the strips' centres.
            const double u = strips ? double(y - box.y0) * m_p.colourStrips / std::max(1, box.height()) - 0.5 : 0.0;
            const int k0 = std::clamp(int(std::floor(u)), 0, std::max(0, m_p.colourStrips - 1));
            const int k1 = std::clamp(int(std::floor(u)) + 1, 0, std::max(0, m_p.colourStrips - 1));
            const float t = float(std::clamp(u - std::floor(u), 0.0, 1.0));
            for (int x = 0; x < w; ++x) {
                const int n = node[std::size_t(y) * w + x];
                if (n < 0) continue;
                graph.addVtx();
                const int b = colourBin(colour.ptr<std::uint8_t>(y) + 3 * x);
                const float fgP = strips ? (1 - t) * m_fgStrip[k0][b] + t * m_fgStrip[k1][b] : m_fgHist[b];
                const float bgP = strips ? (1 - t) * m_bgStrip[k0][b] + t * m_bgStrip[k1][b] : m_bgHist[b];
                double pf = std::clamp(double(prior.at<float>(y, x)), 0.02, 0.98);
                if (m_p.priorDecayPx > 0 && W.at<float>(y, x) < 0.5f)  // outside: a prior that fades with distance
                    pf = std::max(pf, 0.5 * std::exp(-distOut.at<float>(y, x) / (m_p.priorDecayPx * s)));
                if (!(E.at<float>(y, x) <= check)) pf = 0.5;  // the warp has no answer here
                double dFg = -std::log(fgP + alpha) - priorWeight * std::log(pf) - m_p.foregroundBias;
                if (!movement.empty()) {
                    // Moving unlike the background speaks for the object only where the colour does
                    // not speak against it: the flow of a fast leg bleeds onto the clay beside it.
                    const float mv = movement.at<float>(y, x);
                    if (mv < 0 || fgP > bgP) dFg -= mv;
                }
                const double dBg = -std::log(bgP + alpha) - priorWeight * std::log(1.0 - pf);
                source[n] += dBg;  // cut when the pixel is background
                sink[n] += dFg;
            }
        }
        static const int dx[4] = {1, 0, 1, -1}, dy[4] = {0, 1, 1, 1};
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                const int n = node[std::size_t(y) * w + x];
                for (int k = 0; k < 4; ++k) {
                    const int x1 = x + dx[k], y1 = y + dy[k];
                    if (x1 < 0 || x1 >= w || y1 >= h) continue;
                    const int m = node[std::size_t(y1) * w + x1];
                    if (n < 0 && m < 0) continue;
                    const double wgt = gamma / (k >= 2 ? std::sqrt(2.0) : 1.0) * std::exp(-beta * diff2(x, y, x1, y1));
                    if (n >= 0 && m >= 0) graph.addEdges(n, m, wgt, wgt);
                    else if (n >= 0) (m == -2 ? source[n] : sink[n]) += wgt;
                    else (n == -2 ? source[m] : sink[m]) += wgt;
                }
            }
        for (int i = 0; i < nodes; ++i) graph.addTermWeights(i, source[i], sink[i]);
        graph.maxFlow();
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                const int n = node[std::size_t(y) * w + x];
                if (n >= 0) bin.at<std::uint8_t>(y, x) = graph.inSourceSegment(n) ? 1 : 0;
            }
        return bin;
    }

    /// GrabCut (vision/segmentation.h) in the warped mask's box grown by bandPx, its interior
    /// (eroded by bandPx, where the flow is consistent) given as foreground scribbles, one per
    /// run of every third row. Returns 0/1 labels.
    Expected<cv::Mat> boxSegment(const cv::Mat& colour, const cv::Mat& fgBin, const cv::Mat& E, double s,
                                 Progress& progress) {
        const int band = std::max(1, int(std::lround(m_p.bandPx * s)));
        const float check = float(m_p.flowCheckPx * s);
        cv::Mat seeds;
        cv::erode(fgBin, seeds, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * band + 1, 2 * band + 1)));
        std::vector<vision::Scribble> scribbles;
        for (int y = 1; y < seeds.rows - 1; y += 3) {
            int run = -1;
            for (int x = 0; x <= seeds.cols; ++x) {
                const bool on = x < seeds.cols && seeds.at<std::uint8_t>(y, x) && E.at<float>(y, x) <= check;
                if (on && run < 0) run = x;
                if (!on && run >= 0) {
                    vision::Scribble sc;
                    sc.points = {{run + 0.5f, y + 0.5f}, {x - 0.5f + (x - 1 == run ? 0.5f : 0.0f), y + 0.5f}};
                    sc.widthPx = 2.0f;
                    sc.label = vision::ScribbleLabel::Foreground;
                    scribbles.push_back(std::move(sc));
                    run = -1;
                }
            }
        }
        const PixelRect b = maskBounds(viewOf(fgBin));
        PixelRect rect{std::max(1, b.x0 - band), std::max(1, b.y0 - band), std::min(colour.cols - 1, b.x1 + band),
                       std::min(colour.rows - 1, b.y1 + band)};
        vision::SegmentationParams sp = m_p.segmentation;
        sp.softAlpha = false;
        sp.iterations = m_p.grabCutIterations;
        auto r = vision::segment({viewOf(colour), rect, scribbles}, sp, progress);
        if (!r) {
            if (r.error().kind == ErrorKind::Cancelled) return r.error();
            return cv::Mat(fgBin / 255);  // nothing left to decide: keep the warped mask
        }
        // The cut may move the boundary by at most the band: a leak cannot run away over frames.
        cv::Mat reach;
        cv::dilate(fgBin, reach, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * band + 1, 2 * band + 1)));
        cv::Mat out = toMat(r->mask.view()) & reach;
        return cv::Mat(out / 255);
    }

    /// The crop's border rows and columns are background where the crop lies inside the image.
    void markBorderBackground(cv::Mat& labels) const {
        labels.row(0).setTo(cv::GC_BGD);
        labels.row(labels.rows - 1).setTo(cv::GC_BGD);
        labels.col(0).setTo(cv::GC_BGD);
        labels.col(labels.cols - 1).setTo(cv::GC_BGD);
    }

    void runGrabCut(const cv::Mat& colour, cv::Mat& labels) const {
        // GrabCut needs samples of both labels for its mixtures.
        const int fg = cv::countNonZero((labels == cv::GC_FGD) | (labels == cv::GC_PR_FGD));
        const int bg = int(labels.total()) - fg;
        if (fg < 10 || bg < 10) return;
        cv::Mat bgdModel, fgdModel;
        cv::setRNGSeed(1);
        try {
            cv::grabCut(colour, labels, cv::Rect(), bgdModel, fgdModel, m_p.grabCutIterations, cv::GC_INIT_WITH_MASK);
        } catch (const cv::Exception&) {
            // Degenerate colour statistics (a flat crop): keep the warped labels.
        }
    }

    /// Segment again inside the tracker's box, the warped mask giving the probable labels.
    void reanchor(const cv::Mat& colour, const cv::Mat& W, const cv::Rect& crop, const cv::Rect& box, cv::Mat& outMat) {
        cv::Rect area = cv::Rect(box.x - m_p.marginPx, box.y - m_p.marginPx, box.width + 2 * m_p.marginPx,
                                 box.height + 2 * m_p.marginPx) &
                        cv::Rect(0, 0, m_width, m_height);
        const double s = std::min(1.0, double(m_p.workSidePx) / std::max(area.width, area.height));
        const cv::Size ss(std::max(8, int(std::lround(area.width * s))), std::max(8, int(std::lround(area.height * s))));
        cv::Mat c, w(area.size(), CV_32F, cv::Scalar(0));
        cv::resize(colour(area), c, ss, 0, 0, cv::INTER_AREA);
        // The warped mask in full-frame coordinates, restricted to the area.
        cv::Mat wFull(crop.size(), CV_32F);
        cv::resize(W, wFull, crop.size(), 0, 0, cv::INTER_LINEAR);
        const cv::Rect common = crop & area;
        if (common.area() > 0)
            wFull(common - crop.tl()).copyTo(w(common - area.tl()));
        cv::Mat ws;
        cv::resize(w, ws, ss, 0, 0, cv::INTER_AREA);
        const cv::Rect boxS(int((box.x - area.x) * s), int((box.y - area.y) * s), int(box.width * s), int(box.height * s));
        cv::Mat labels(ss, CV_8U, cv::Scalar(cv::GC_BGD));
        for (int y = 0; y < ss.height; ++y)
            for (int x = 0; x < ss.width; ++x)
                if (boxS.contains({x, y})) labels.at<std::uint8_t>(y, x) = ws.at<float>(y, x) >= 0.5f ? cv::GC_PR_FGD : cv::GC_PR_BGD;
        if (cv::countNonZero(labels == cv::GC_PR_FGD) < 10)  // nothing warped into the box: GrabCut from the box
            labels(boxS & cv::Rect(0, 0, ss.width, ss.height)).setTo(cv::GC_PR_FGD);
        runGrabCut(c, labels);
        cv::Mat bin = ((labels == cv::GC_FGD) | (labels == cv::GC_PR_FGD)) / 255;
        cv::Mat binF, up;
        bin.convertTo(binF, CV_32F);
        cv::resize(binF, up, area.size(), 0, 0, cv::INTER_LINEAR);
        outMat.setTo(0);
        cv::Mat full = up >= 0.5f;
        full.copyTo(outMat(area));
    }

    void startTracker() {
        m_tracker.release();
        if (!m_p.tracker) return;
        const PixelRect box = maskBounds(viewOf(static_cast<const cv::Mat&>(m_mask)));
        if (box.width() < 4 || box.height() < 4) return;
        m_trackScale = std::min(1.0, 480.0 / std::max(m_width, m_height));
        cv::Mat small;
        cv::resize(m_colour, small, cv::Size(), m_trackScale, m_trackScale, cv::INTER_AREA);
        cv::TrackerCSRT::Params tp;
        m_tracker = cv::TrackerCSRT::create(tp);
        const cv::Rect r(int(box.x0 * m_trackScale), int(box.y0 * m_trackScale),
                         std::max(2, int(box.width() * m_trackScale)), std::max(2, int(box.height() * m_trackScale)));
        try {
            m_tracker->init(small, r);
        } catch (const cv::Exception&) {
            m_tracker.release();
        }
    }

    PropagationParams m_p;
    int m_width = 0, m_height = 0;
    cv::Mat m_grey, m_colour, m_mask;
    cv::Ptr<cv::Tracker> m_tracker;
    double m_trackScale = 1.0;
    int m_reanchors = 0;
    std::vector<float> m_fgHist, m_bgHist;
    std::vector<std::vector<float>> m_fgStrip, m_bgStrip;  // per strip of the object's box (colourStrips > 1)
};

}  // namespace

std::unique_ptr<MaskPropagator> makeFlowPropagator(const PropagationParams& params) {
    return std::make_unique<FlowPropagator>(params);
}

Expected<Image> segmentFirstFrame(ConstImageView frame, const PixelRect& rect,
                                  const std::vector<vision::Scribble>& scribbles, const PropagationParams& params,
                                  Progress& progress) {
    vision::SegmentationParams sp = params.segmentation;
    sp.softAlpha = false;
    auto r = vision::segment({frame, rect, scribbles}, sp, progress);
    if (!r) return r.error();
    return std::move(r->mask);
}

Image spreadMask(ConstImageView mask, float px) {
    Image out(mask.width(), mask.height(), 1, PixelType::U8);
    cv::Mat in = toMat(mask), o = toMat(out.view());
    const int r = int(std::lround(px));
    if (r <= 0) in.copyTo(o);
    else cv::dilate(in, o, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * r + 1, 2 * r + 1)));
    return out;
}

cv::Mat srgbBgr8(ConstImageView linear) {
    static const std::vector<std::uint8_t> lut = [] {
        std::vector<std::uint8_t> t(4097);
        for (int i = 0; i <= 4096; ++i)
            t[i] = std::uint8_t(std::clamp(std::lround(linearToSrgb(i / 4096.0f) * 255.0f), 0L, 255L));
        return t;
    }();
    cv::Mat out(linear.height(), linear.width(), CV_8UC3);
    const int ch = linear.channels();
    if (linear.type() == PixelType::U8) {  // already encoded
        for (int y = 0; y < linear.height(); ++y) {
            const std::uint8_t* in = linear.row<std::uint8_t>(y);
            std::uint8_t* o = out.ptr<std::uint8_t>(y);
            for (int x = 0; x < linear.width(); ++x)
                for (int c = 0; c < 3; ++c) o[3 * x + c] = in[x * ch + (ch >= 3 ? 2 - c : 0)];
        }
        return out;
    }
    Image f;
    ConstImageView v = linear;
    if (linear.type() != PixelType::Float) {
        f = convert(linear, PixelType::Float);
        v = f.view();
    }
    for (int y = 0; y < v.height(); ++y) {
        const float* in = v.row<float>(y);
        std::uint8_t* o = out.ptr<std::uint8_t>(y);
        for (int x = 0; x < v.width(); ++x)
            for (int c = 0; c < 3; ++c) {
                const float l = in[x * ch + (ch >= 3 ? 2 - c : 0)];
                o[3 * x + c] = lut[std::size_t((l > 0.0f ? (l < 1.0f ? l : 1.0f) : 0.0f) * 4096.0f + 0.5f)];
            }
    }
    return out;
}

PixelRect maskBounds(ConstImageView mask) {
    int x0 = mask.width(), y0 = mask.height(), x1 = 0, y1 = 0;
    for (int y = 0; y < mask.height(); ++y) {
        const std::uint8_t* r = mask.row<std::uint8_t>(y);
        for (int x = 0; x < mask.width(); ++x)
            if (r[x] > 127) {
                x0 = std::min(x0, x);
                x1 = std::max(x1, x + 1);
                y0 = std::min(y0, y);
                y1 = std::max(y1, y + 1);
            }
    }
    if (x1 <= x0) return {};
    return {x0, y0, x1, y1};
}

}  // namespace tl::retime
