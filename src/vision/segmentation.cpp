#include "vision/segmentation.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <sstream>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/imgproc/detail/gcgraph.hpp>
#include <opencv2/ximgproc/edge_filter.hpp>

#include "core/color/transfer.h"
#include "core/parallel.h"

namespace tl::vision {

namespace {

// Labels, OpenCV's GrabCut codes: bit 0 is "foreground", bit 1 "free" (probable).
constexpr std::uint8_t kBg = cv::GC_BGD, kFg = cv::GC_FGD, kFreeBg = cv::GC_PR_BGD, kFreeFg = cv::GC_PR_FGD;
// fullFixed: no constraint at full resolution.
constexpr std::uint8_t kUnconstrained = 255;

bool isFree(std::uint8_t l) { return (l & 2) != 0; }
bool isFg(std::uint8_t l) { return (l & 1) != 0; }

}  // namespace

// ---------------------------------------------------------------------------------------------
// Gaussian mixture of RGB colours (0…255), full covariance, as in GrabCut and cv::grabCut. (In a
// named namespace: the session state holds two.)

namespace detail {

class Gmm {
public:
    static constexpr int kMax = 10;

    int count() const { return m_count; }

    /// Σ_k π_k N(c; μ_k, Σ_k).
    double probability(const float* c) const {
        double p = 0;
        for (int k = 0; k < m_count; ++k) p += componentDensity(k, c);
        return p;
    }
    /// argmax_k π_k N(c; μ_k, Σ_k), compared as log-densities (no exp).
    int component(const float* c) const {
        int best = 0;
        double bestL = -std::numeric_limits<double>::infinity();
        for (int k = 0; k < m_count; ++k) {
            if (m_coef[k] <= 0) continue;
            const double l = m_logCoef[k] - 0.5 * mahalanobis2(k, c);
            if (l > bestL) { bestL = l; best = k; }
        }
        return best;
    }

    /// Moments of the samples given to add(); learn() turns them into the mixture.
    struct Accumulator {
        int count = 0;
        std::array<double, kMax> n{};
        std::array<std::array<double, 3>, kMax> sum{};
        std::array<std::array<double, 9>, kMax> prod{};
        explicit Accumulator(int k) : count(k) {}
        void add(int k, const float* c) {
            n[k] += 1;
            for (int i = 0; i < 3; ++i) {
                sum[k][i] += c[i];
                for (int j = 0; j < 3; ++j) prod[k][i * 3 + j] += double(c[i]) * c[j];
            }
        }
        double total() const {
            double t = 0;
            for (int k = 0; k < count; ++k) t += n[k];
            return t;
        }
    };

    /// The mixture of the accumulated samples. With no samples at all the mixture is kept as it
    /// is (a label that lost all its free pixels keeps its last colours).
    void learn(const Accumulator& a) {
        const double total = a.total();
        if (total <= 0) return;
        m_count = a.count;
        for (int k = 0; k < m_count; ++k) {
            m_coef[k] = 0;
            if (a.n[k] <= 0) continue;
            const double w = a.n[k] / total;
            double mean[3], cov[9];
            for (int i = 0; i < 3; ++i) mean[i] = a.sum[k][i] / a.n[k];
            for (int i = 0; i < 3; ++i)
                for (int j = 0; j < 3; ++j) cov[i * 3 + j] = a.prod[k][i * 3 + j] / a.n[k] - mean[i] * mean[j];
            // A small variance on the diagonal keeps a component of (near-)identical colours —
            // a flat region, a clipped highlight — invertible; OpenCV adds the same 0.01.
            for (int i = 0; i < 3; ++i) cov[i * 4] += 0.01;
            const double det = cov[0] * (cov[4] * cov[8] - cov[5] * cov[7]) -
                               cov[1] * (cov[3] * cov[8] - cov[5] * cov[6]) +
                               cov[2] * (cov[3] * cov[7] - cov[4] * cov[6]);
            if (!(det > std::numeric_limits<double>::epsilon())) continue;
            double* inv = m_inv[k].data();
            inv[0] = (cov[4] * cov[8] - cov[5] * cov[7]) / det;
            inv[1] = -(cov[1] * cov[8] - cov[2] * cov[7]) / det;
            inv[2] = (cov[1] * cov[5] - cov[2] * cov[4]) / det;
            inv[3] = -(cov[3] * cov[8] - cov[5] * cov[6]) / det;
            inv[4] = (cov[0] * cov[8] - cov[2] * cov[6]) / det;
            inv[5] = -(cov[0] * cov[5] - cov[2] * cov[3]) / det;
            inv[6] = (cov[3] * cov[7] - cov[4] * cov[6]) / det;
            inv[7] = -(cov[0] * cov[7] - cov[1] * cov[6]) / det;
            inv[8] = (cov[0] * cov[4] - cov[1] * cov[3]) / det;
            for (int i = 0; i < 3; ++i) m_mean[k][i] = mean[i];
            m_coef[k] = w / std::sqrt(det) * 0.063493635934240969;  // (2π)^−3/2
            m_logCoef[k] = std::log(m_coef[k]);
        }
    }

private:
    /// (c − μ_k)ᵀ Σ_k⁻¹ (c − μ_k).
    double mahalanobis2(int k, const float* c) const {
        const double d0 = c[0] - m_mean[k][0], d1 = c[1] - m_mean[k][1], d2 = c[2] - m_mean[k][2];
        const double* i = m_inv[k].data();
        return d0 * (d0 * i[0] + d1 * i[3] + d2 * i[6]) + d1 * (d0 * i[1] + d1 * i[4] + d2 * i[7]) +
               d2 * (d0 * i[2] + d1 * i[5] + d2 * i[8]);
    }
    double componentDensity(int k, const float* c) const {
        if (m_coef[k] <= 0) return 0;
        return m_coef[k] * std::exp(-0.5 * mahalanobis2(k, c));
    }

    int m_count = 0;
    std::array<double, kMax> m_coef{};
    std::array<double, kMax> m_logCoef{};
    std::array<std::array<double, 3>, kMax> m_mean{};
    std::array<std::array<double, 9>, kMax> m_inv{};
};

}  // namespace detail

namespace {

using detail::Gmm;

/// Mixtures from k-means clusters of the two labels' colours (GrabCut's initialization).
/// cv::kmeans draws its seeds from cv::theRNG(); the session seeds it and puts the caller's
/// state back, so a result depends on nothing but the input and the parameters.
void initModels(const cv::Mat& img, const cv::Mat1b& labels, int components, int seed, Gmm& fg, Gmm& bg) {
    std::vector<cv::Vec3f> samples[2];
    for (int y = 0; y < img.rows; ++y) {
        const cv::Vec3f* row = img.ptr<cv::Vec3f>(y);
        const std::uint8_t* l = labels[y];
        for (int x = 0; x < img.cols; ++x) samples[isFg(l[x]) ? 1 : 0].push_back(row[x]);
    }
    cv::RNG& rng = cv::theRNG();
    const std::uint64_t saved = rng.state;
    rng.state = std::uint64_t(seed) * 0x9E3779B97F4A7C15ull + 1;
    for (int s = 0; s < 2; ++s) {
        const int n = int(samples[s].size());
        const int k = std::min(components, n);
        Gmm::Accumulator acc(k);
        if (k > 1) {
            cv::Mat data(n, 3, CV_32F, samples[s].data());
            cv::Mat1i cluster;
            cv::kmeans(data, k, cluster, cv::TermCriteria(cv::TermCriteria::MAX_ITER, 10, 0.0), 1,
                       cv::KMEANS_PP_CENTERS);
            for (int i = 0; i < n; ++i) acc.add(cluster(i), &samples[s][i][0]);
        } else {
            for (int i = 0; i < n; ++i) acc.add(0, &samples[s][i][0]);
        }
        (s ? fg : bg).learn(acc);
    }
    rng.state = saved;
}

/// One GrabCut model step: every pixel to its label's most likely component, then both
/// mixtures re-learnt from those assignments.
void learnModels(const cv::Mat& img, const cv::Mat1b& labels, Gmm& fg, Gmm& bg) {
    Gmm::Accumulator acc[2] = {Gmm::Accumulator(bg.count()), Gmm::Accumulator(fg.count())};
    cv::Mat1b comp(img.size());
    // Assignments are independent per pixel (parallel); the sums run in raster order so the
    // models do not depend on the thread count.
    parallelFor(img.rows, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y) {
            const cv::Vec3f* row = img.ptr<cv::Vec3f>(y);
            const std::uint8_t* l = labels[y];
            std::uint8_t* c = comp[y];
            for (int x = 0; x < img.cols; ++x) c[x] = std::uint8_t((isFg(l[x]) ? fg : bg).component(&row[x][0]));
        }
    });
    for (int y = 0; y < img.rows; ++y) {
        const cv::Vec3f* row = img.ptr<cv::Vec3f>(y);
        const std::uint8_t* l = labels[y];
        const std::uint8_t* c = comp[y];
        for (int x = 0; x < img.cols; ++x) acc[isFg(l[x]) ? 1 : 0].add(c[x], &row[x][0]);
    }
    bg.learn(acc[0]);
    fg.learn(acc[1]);
}

/// β = 1 / (2 ⟨|z_p − z_q|²⟩) over the 8-neighbour pairs of `img` (each pair once).
double smoothnessBeta(const cv::Mat& img) {
    double sum = 0;
    double pairs = 0;
    for (int y = 0; y < img.rows; ++y) {
        const cv::Vec3f* row = img.ptr<cv::Vec3f>(y);
        const cv::Vec3f* up = y > 0 ? img.ptr<cv::Vec3f>(y - 1) : nullptr;
        double rowSum = 0;
        for (int x = 0; x < img.cols; ++x) {
            const cv::Vec3f z = row[x];
            auto d2 = [&](const cv::Vec3f& q) {
                const cv::Vec3f d = z - q;
                return double(d.dot(d));
            };
            if (x > 0) rowSum += d2(row[x - 1]);
            if (up) {
                if (x > 0) rowSum += d2(up[x - 1]);
                rowSum += d2(up[x]);
                if (x + 1 < img.cols) rowSum += d2(up[x + 1]);
            }
        }
        sum += rowSum;
        pairs += (img.cols - 1) + (y > 0 ? 3.0 * img.cols - 2 : 0.0);
    }
    if (sum <= 0 || pairs <= 0) return 0;
    return 1.0 / (2.0 * sum / pairs);
}

/// Bounding box of the free pixels (empty when there are none).
cv::Rect freeBounds(const cv::Mat1b& labels) {
    int x0 = labels.cols, y0 = labels.rows, x1 = -1, y1 = -1;
    for (int y = 0; y < labels.rows; ++y) {
        const std::uint8_t* l = labels[y];
        for (int x = 0; x < labels.cols; ++x)
            if (isFree(l[x])) {
                x0 = std::min(x0, x);
                x1 = std::max(x1, x);
                y0 = std::min(y0, y);
                y1 = std::max(y1, y);
            }
    }
    if (x1 < 0) return {};
    return cv::Rect(x0, y0, x1 - x0 + 1, y1 - y0 + 1);
}

/// One min-cut over the free pixels of `labels` with the mixtures' data terms and the contrast-
/// sensitive boundary term; the free pixels get the cut's labels. Fixed pixels are no graph
/// nodes: the boundary term between a free pixel p and a fixed neighbour q is paid when p takes
/// the other label, so it is added to p's data term for that label. Returns the number of free
/// pixels that changed label; `nodes` receives the graph size.
int cutFree(const cv::Mat& img, cv::Mat1b& labels, const Gmm& fg, const Gmm& bg, double beta, double gamma,
            int* nodes) {
    const cv::Rect roi = freeBounds(labels);
    *nodes = 0;
    if (roi.empty()) return 0;

    cv::Mat1i index(roi.size(), -1);
    int n = 0;
    for (int y = 0; y < roi.height; ++y)
        for (int x = 0; x < roi.width; ++x)
            if (isFree(labels(roi.y + y, roi.x + x))) index(y, x) = n++;
    *nodes = n;

    // Data terms, in parallel: D_bg (paid on the sink side, i.e. when p is background) and D_fg.
    std::vector<double> costBg(n), costFg(n);
    parallelFor(roi.height, [&](int r0, int r1) {
        for (int y = r0; y < r1; ++y) {
            const cv::Vec3f* row = img.ptr<cv::Vec3f>(roi.y + y) + roi.x;
            const int* id = index[y];
            for (int x = 0; x < roi.width; ++x) {
                if (id[x] < 0) continue;
                const float* c = &row[x][0];
                costBg[id[x]] = -std::log(std::max(bg.probability(c), std::numeric_limits<double>::min()));
                costFg[id[x]] = -std::log(std::max(fg.probability(c), std::numeric_limits<double>::min()));
            }
        }
    });

    cv::detail::GCGraph<double> graph;
    graph.create(unsigned(n), unsigned(8 * n));
    for (int i = 0; i < n; ++i) graph.addVtx();

    static constexpr int kDx[8] = {-1, -1, 0, 1, 1, 1, 0, -1};
    static constexpr int kDy[8] = {0, -1, -1, -1, 0, 1, 1, 1};
    const double diagonal = gamma / std::sqrt(2.0);
    for (int y = 0; y < roi.height; ++y) {
        const int gy = roi.y + y;
        for (int x = 0; x < roi.width; ++x) {
            const int p = index(y, x);
            if (p < 0) continue;
            const int gx = roi.x + x;
            const cv::Vec3f z = img.at<cv::Vec3f>(gy, gx);
            double source = costBg[p], sink = costFg[p];
            for (int d = 0; d < 8; ++d) {
                const int qx = gx + kDx[d], qy = gy + kDy[d];
                if (qx < 0 || qy < 0 || qx >= img.cols || qy >= img.rows) continue;
                const std::uint8_t lq = labels(qy, qx);
                const bool qFree = isFree(lq);
                // Free pairs are added once, from the later pixel (directions 0–3 look back).
                if (qFree && d >= 4) continue;
                const cv::Vec3f diff = z - img.at<cv::Vec3f>(qy, qx);
                const double w = ((d & 1) ? diagonal : gamma) * std::exp(-beta * double(diff.dot(diff)));
                if (qFree) graph.addEdges(p, index(qy - roi.y, qx - roi.x), w, w);
                else if (isFg(lq)) source += w;  // p background next to fixed foreground
                else sink += w;                  // p foreground next to fixed background
            }
            graph.addTermWeights(p, source, sink);
        }
    }
    graph.maxFlow();

    int changed = 0;
    for (int y = 0; y < roi.height; ++y)
        for (int x = 0; x < roi.width; ++x) {
            const int p = index(y, x);
            if (p < 0) continue;
            std::uint8_t& l = labels(roi.y + y, roi.x + x);
            const std::uint8_t nl = graph.inSourceSegment(p) ? kFreeFg : kFreeBg;
            changed += nl != l;
            l = nl;
        }
    return changed;
}

/// Pixels of the scribble that its stroke covers by half or more, drawn at `scale`.
cv::Mat1b scribbleCoverage(const Scribble& s, cv::Size size, double scaleX, double scaleY, float minWidth) {
    Image cover(size.width, size.height, 1, PixelType::U8);
    std::vector<glm::vec2> pts;
    pts.reserve(s.points.size());
    for (const glm::vec2& p : s.points) pts.push_back({float(p.x * scaleX), float(p.y * scaleY)});
    const float w = std::max(float(s.widthPx * std::sqrt(scaleX * scaleY)), minWidth);
    drawStroke(cover.view(), pts, w, 1.0f);
    cv::Mat1b out;
    cv::compare(toMat(cover.view()), 128, out, cv::CMP_GE);
    return out;
}

Status validateScribble(const Scribble& s, std::size_t index) {
    std::ostringstream what;
    what << "segmentation: scribble " << index;
    if (s.points.size() < 2)
        return Error::badInput(what.str() + " has " + std::to_string(s.points.size()) +
                               " point(s); a stroke needs at least 2.");
    if (!(s.widthPx > 0) || !std::isfinite(s.widthPx))
        return Error::badInput(what.str() + " has width " + std::to_string(s.widthPx) + " px; it must be positive.");
    for (const glm::vec2& p : s.points)
        if (!std::isfinite(p.x) || !std::isfinite(p.y))
            return Error::badInput(what.str() + " has a point that is not a finite number.");
    return {};
}

/// The image as CV_32FC3 of sRGB-encoded values on 0…255 (see the header comment).
Expected<cv::Mat> workingColour(ConstImageView image) {
    if (image.empty() || image.data() == nullptr)
        return Error::badInput("segmentation: the image is empty.");
    if (image.channels() != 3 && image.channels() != 4)
        return Error::badInput("segmentation: the image has " + std::to_string(image.channels()) +
                               " channel(s); segmentation needs 3 (RGB) or 4 (RGBA).");
    const cv::Mat src = toMat(image);
    cv::Mat rgb;
    if (image.channels() == 4) {
        rgb.create(src.size(), CV_MAKETYPE(src.depth(), 3));
        const int fromTo[] = {0, 0, 1, 1, 2, 2};
        cv::mixChannels(&src, 1, &rgb, 1, fromTo, 3);
    } else {
        rgb = src;
    }
    cv::Mat out;
    switch (image.type()) {
    case PixelType::U8: rgb.convertTo(out, CV_32F); break;
    case PixelType::U16: rgb.convertTo(out, CV_32F, 255.0 / 65535.0); break;
    case PixelType::Half:
    case PixelType::Float: {
        rgb.convertTo(out, CV_32F);
        parallelFor(out.rows, [&](int y0, int y1) {
            for (int y = y0; y < y1; ++y) {
                float* r = out.ptr<float>(y);
                for (int i = 0; i < out.cols * 3; ++i) {
                    const float v = std::isfinite(r[i]) ? std::clamp(r[i], 0.0f, 1.0f) : 0.0f;
                    r[i] = 255.0f * linearToSrgb(v);
                }
            }
        });
        break;
    }
    }
    return out;
}

std::string rectText(const PixelRect& r) {
    std::ostringstream os;
    os << "x " << r.x0 << "–" << r.x1 << ", y " << r.y0 << "–" << r.y1;
    return os.str();
}

}  // namespace

struct InteractiveSegmentation::State {
    SegmentationParams params;
    cv::Mat full;              // CV_32FC3, 0…255
    cv::Mat coarse;            // the coarse level (shares `full` when the image is small)
    bool multiscale = false;
    double scaleX = 1, scaleY = 1;  // coarse size / full size
    PixelRect rect;            // clipped to the image
    cv::Mat1b coarseLabels;    // GrabCut codes
    cv::Mat1b fullFixed;       // kBg / kFg where the rectangle or a scribble decides, else kUnconstrained
    detail::Gmm fg, bg;
    double coarseBeta = 0;
    double fullBeta = -1;      // computed when first needed
    int scribbleCount = 0;
    SegmentationResult result;

    void applyScribble(const Scribble& s) {
        const std::uint8_t label = s.label == ScribbleLabel::Foreground ? kFg : kBg;
        if (multiscale) {
            coarseLabels.setTo(label, scribbleCoverage(s, coarse.size(), scaleX, scaleY, 1.5f));
            fullFixed.setTo(label, scribbleCoverage(s, full.size(), 1.0, 1.0, 1.0f));
        } else {
            coarseLabels.setTo(label, scribbleCoverage(s, coarse.size(), 1.0, 1.0, 1.0f));
        }
        ++scribbleCount;
    }

    Status checkLabels() const {
        int fgCount = 0, bgCount = 0;
        for (int y = 0; y < coarseLabels.rows; ++y)
            for (int x = 0; x < coarseLabels.cols; ++x) (isFg(coarseLabels(y, x)) ? fgCount : bgCount)++;
        if (bgCount == 0)
            return Error::badInput("segmentation: nothing is background; draw a rectangle smaller than the image "
                                   "or a background scribble.");
        if (fgCount == 0)
            return Error::badInput("segmentation: nothing can be foreground; the background scribbles cover the "
                                   "whole rectangle.");
        return {};
    }

    /// Coarse iterations (model step + min-cut) until `maxIterations` or convergence, then the
    /// fine step. Progress: `maxIterations` + 1 units.
    Status run(int maxIterations, Progress& progress) {
        const int total = maxIterations + 1;
        SegmentationStats& st = result.stats;
        st = {};
        st.coarseWidth = coarse.cols;
        st.coarseHeight = coarse.rows;
        for (int it = 0; it < maxIterations; ++it) {
            if (!progress.step("segmentation", it, total)) return Error::cancelled();
            learnModels(coarse, coarseLabels, fg, bg);
            int nodes = 0;
            const int changed = cutFree(coarse, coarseLabels, fg, bg, coarseBeta, params.smoothness, &nodes);
            st.coarseFreePixels = nodes;
            st.coarseIterations = it + 1;
            if (nodes == 0 || changed <= params.convergence * nodes) break;
        }
        if (!progress.step("segmentation", maxIterations, total)) return Error::cancelled();
        cv::Mat1b finalLabels = multiscale ? refine() : coarseLabels;
        makeResult(finalLabels);
        progress.step("segmentation", total, total);
        return {};
    }

    /// The full-resolution labels from the coarse ones (see the header comment).
    cv::Mat1b refine() {
        SegmentationStats& st = result.stats;
        cv::Mat1b coarseFg;
        cv::compare(coarseLabels & 1, 0, coarseFg, cv::CMP_GT);
        const int b = params.bandPx;
        cv::Mat1b labels(full.size());
        if (params.refinement == SegmentationRefinement::GuidedFilter) {
            cv::Mat1f up;
            cv::Mat1f coarseF;
            coarseFg.convertTo(coarseF, CV_32F, 1.0 / 255.0);
            cv::resize(coarseF, up, full.size(), 0, 0, cv::INTER_LINEAR);
            cv::Mat1b m0;
            cv::compare(up, 0.5, m0, cv::CMP_GE);
            cv::Mat1b band = boundaryBand(m0, b);
            const cv::Rect roi = grownBounds(band, b);
            cv::Mat1f filtered = up.clone();
            if (!roi.empty()) {
                cv::Mat guide;
                full(roi).convertTo(guide, CV_32F, 1.0 / 255.0);
                cv::Mat1f f;
                cv::ximgproc::guidedFilter(guide, up(roi), f, b, params.alphaEpsilon, CV_32F);
                f.copyTo(filtered(roi));
            }
            int n = 0;
            for (int y = 0; y < labels.rows; ++y)
                for (int x = 0; x < labels.cols; ++x) {
                    const std::uint8_t fixedL = fullFixed(y, x);
                    if (fixedL != kUnconstrained) labels(y, x) = fixedL;
                    else if (band(y, x)) { labels(y, x) = filtered(y, x) >= 0.5f ? kFreeFg : kFreeBg; ++n; }
                    else labels(y, x) = m0(y, x) ? kFg : kBg;
                }
            st.bandFreePixels = n;
            return labels;
        }
        cv::Mat1b m0;
        cv::resize(coarseFg, m0, full.size(), 0, 0, cv::INTER_LINEAR);
        cv::compare(m0, 128, m0, cv::CMP_GE);
        if (params.refinement == SegmentationRefinement::None) {
            for (int y = 0; y < labels.rows; ++y)
                for (int x = 0; x < labels.cols; ++x) {
                    const std::uint8_t fixedL = fullFixed(y, x);
                    labels(y, x) = fixedL != kUnconstrained ? fixedL : (m0(y, x) ? kFreeFg : kFreeBg);
                }
            return labels;
        }
        // BandGraphCut.
        cv::Mat1b band = boundaryBand(m0, b);
        for (int y = 0; y < labels.rows; ++y)
            for (int x = 0; x < labels.cols; ++x) {
                const std::uint8_t fixedL = fullFixed(y, x);
                if (fixedL != kUnconstrained) labels(y, x) = fixedL;
                else if (band(y, x)) labels(y, x) = m0(y, x) ? kFreeFg : kFreeBg;
                else labels(y, x) = m0(y, x) ? kFg : kBg;
            }
        if (fullBeta < 0) fullBeta = smoothnessBeta(full);
        int nodes = 0;
        cutFree(full, labels, fg, bg, fullBeta, params.smoothness, &nodes);
        st.bandFreePixels = nodes;
        return labels;
    }

    /// Pixels within `r` (Chebyshev distance) of the boundary of a 0/255 mask.
    static cv::Mat1b boundaryBand(const cv::Mat1b& m, int r) {
        const cv::Mat k = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * r + 1, 2 * r + 1));
        cv::Mat1b dil, ero, band;
        cv::dilate(m, dil, k, cv::Point(-1, -1), 1, cv::BORDER_REPLICATE);
        cv::erode(m, ero, k, cv::Point(-1, -1), 1, cv::BORDER_REPLICATE);
        cv::compare(dil, ero, band, cv::CMP_NE);
        return band;
    }

    /// Bounding box of the nonzero pixels grown by `r`, clipped.
    static cv::Rect grownBounds(const cv::Mat1b& m, int r) {
        const cv::Rect b = cv::boundingRect(m);
        if (b.empty()) return {};
        return cv::Rect(b.x - r, b.y - r, b.width + 2 * r, b.height + 2 * r) & cv::Rect(0, 0, m.cols, m.rows);
    }

    void makeResult(const cv::Mat1b& labels) {
        Image mask(labels.cols, labels.rows, 1, PixelType::U8);
        cv::Mat m = toMat(mask.view());
        cv::compare(labels & 1, 0, m, cv::CMP_GT);
        result.mask = std::move(mask);
        result.alpha = Image();
        if (!params.softAlpha) return;

        Image alpha(labels.cols, labels.rows, 1, PixelType::Float);
        cv::Mat1f a = toMat(alpha.view());
        m.convertTo(a, CV_32F, 1.0 / 255.0);
        const int r = params.alphaRadiusPx;
        const cv::Mat1b band = boundaryBand(m, r);
        const cv::Rect roi = grownBounds(band, r);
        if (!roi.empty()) {
            cv::Mat guide;
            full(roi).convertTo(guide, CV_32F, 1.0 / 255.0);
            cv::Mat1f f;
            cv::ximgproc::guidedFilter(guide, a(roi).clone(), f, r, params.alphaEpsilon, CV_32F);
            for (int y = 0; y < roi.height; ++y)
                for (int x = 0; x < roi.width; ++x) {
                    const int gx = roi.x + x, gy = roi.y + y;
                    if (!band(gy, gx)) continue;
                    // Hard constraints stay hard in the matte.
                    const std::uint8_t fixedL = multiscale ? fullFixed(gy, gx) : std::uint8_t(isFree(labels(gy, gx)) ? kUnconstrained : labels(gy, gx));
                    if (fixedL != kUnconstrained) continue;
                    a(gy, gx) = std::clamp(f(y, x), 0.0f, 1.0f);
                }
        }
        result.alpha = std::move(alpha);
    }
};

InteractiveSegmentation::InteractiveSegmentation(std::unique_ptr<State> s) : m_state(std::move(s)) {}
InteractiveSegmentation::InteractiveSegmentation(InteractiveSegmentation&&) noexcept = default;
InteractiveSegmentation& InteractiveSegmentation::operator=(InteractiveSegmentation&&) noexcept = default;
InteractiveSegmentation::~InteractiveSegmentation() = default;

const SegmentationResult& InteractiveSegmentation::result() const { return m_state->result; }

Expected<InteractiveSegmentation> InteractiveSegmentation::start(const SegmentationInput& input,
                                                                 const SegmentationParams& params,
                                                                 Progress& progress) {
    Expected<cv::Mat> colour = workingColour(input.image);
    if (!colour) return colour.error();
    const int w = input.image.width(), h = input.image.height();
    const PixelRect& r = input.rect;
    if (r.empty())
        return Error::badInput("segmentation: the rectangle (" + rectText(r) + ") is empty; draw a box around the object.");
    const PixelRect clipped{std::max(r.x0, 0), std::max(r.y0, 0), std::min(r.x1, w), std::min(r.y1, h)};
    if (clipped.empty())
        return Error::badInput("segmentation: the rectangle (" + rectText(r) + ") lies outside the " +
                               std::to_string(w) + "x" + std::to_string(h) + " image.");
    for (std::size_t i = 0; i < input.scribbles.size(); ++i)
        if (Status s = validateScribble(input.scribbles[i], i); !s) return s.error();
    if (params.components < 1 || params.components > detail::Gmm::kMax)
        return Error::badInput("segmentation: components is " + std::to_string(params.components) + "; expected 1 to 10.");
    if (params.iterations < 1 || params.incrementalIterations < 1 || params.workingSidePx < 1 || params.bandPx < 1 ||
        params.alphaRadiusPx < 1)
        return Error::badInput("segmentation: iterations, working size, band and alpha radius must be at least 1.");

    auto st = std::make_unique<State>();
    st->params = params;
    st->full = std::move(*colour);
    st->rect = clipped;
    const int longSide = std::max(w, h);
    st->multiscale = longSide > params.workingSidePx;
    if (st->multiscale) {
        const double s = double(params.workingSidePx) / longSide;
        const int cw = std::max(1, int(std::lround(w * s))), ch = std::max(1, int(std::lround(h * s)));
        cv::resize(st->full, st->coarse, cv::Size(cw, ch), 0, 0, cv::INTER_AREA);
        st->scaleX = double(cw) / w;
        st->scaleY = double(ch) / h;
        st->fullFixed = cv::Mat1b(h, w, kBg);
        st->fullFixed(cv::Rect(clipped.x0, clipped.y0, clipped.width(), clipped.height())).setTo(kUnconstrained);
    } else {
        st->coarse = st->full;
    }
    // The rectangle at the coarse level: every coarse pixel it touches is free.
    const int cx0 = int(std::floor(clipped.x0 * st->scaleX)), cy0 = int(std::floor(clipped.y0 * st->scaleY));
    const int cx1 = std::min(st->coarse.cols, std::max(cx0 + 1, int(std::ceil(clipped.x1 * st->scaleX))));
    const int cy1 = std::min(st->coarse.rows, std::max(cy0 + 1, int(std::ceil(clipped.y1 * st->scaleY))));
    st->coarseLabels = cv::Mat1b(st->coarse.size(), kBg);
    st->coarseLabels(cv::Rect(cx0, cy0, cx1 - cx0, cy1 - cy0)).setTo(kFreeFg);
    for (const Scribble& s : input.scribbles) st->applyScribble(s);
    if (Status s = st->checkLabels(); !s) return s.error();

    st->coarseBeta = smoothnessBeta(st->coarse);
    initModels(st->coarse, st->coarseLabels, params.components, params.seed, st->fg, st->bg);
    if (Status s = st->run(params.iterations, progress); !s) return s.error();
    return InteractiveSegmentation(std::move(st));
}

Expected<SegmentationResult> InteractiveSegmentation::addScribble(const Scribble& scribble, Progress& progress) {
    State& st = *m_state;
    if (Status s = validateScribble(scribble, std::size_t(st.scribbleCount)); !s) return s.error();
    // What a refused or cancelled scribble must leave as it was.
    const cv::Mat1b coarseBefore = st.coarseLabels.clone();
    const cv::Mat1b fullBefore = st.fullFixed.empty() ? cv::Mat1b() : st.fullFixed.clone();
    const detail::Gmm fgBefore = st.fg, bgBefore = st.bg;
    const SegmentationStats statsBefore = st.result.stats;
    auto restore = [&] {
        st.coarseLabels = coarseBefore;
        st.fullFixed = fullBefore;
        st.fg = fgBefore;
        st.bg = bgBefore;
        st.result.stats = statsBefore;
        --st.scribbleCount;
    };
    st.applyScribble(scribble);
    if (Status s = st.checkLabels(); !s) {
        restore();
        return s.error();
    }
    if (Status s = st.run(st.params.incrementalIterations, progress); !s) {
        restore();
        return s.error();
    }
    SegmentationResult out;
    out.mask = st.result.mask.clone();
    if (!st.result.alpha.empty()) out.alpha = st.result.alpha.clone();
    out.stats = st.result.stats;
    return out;
}

Expected<SegmentationResult> segment(const SegmentationInput& input, const SegmentationParams& params,
                                     Progress& progress) {
    Expected<InteractiveSegmentation> s = InteractiveSegmentation::start(input, params, progress);
    if (!s) return s.error();
    SegmentationResult out;
    const SegmentationResult& r = s->result();
    out.mask = r.mask.clone();
    if (!r.alpha.empty()) out.alpha = r.alpha.clone();
    out.stats = r.stats;
    return out;
}

}  // namespace tl::vision
