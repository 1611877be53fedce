#include "vision/patch_inpaint.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "core/parallel.h"
#include "solvers/poisson.h"

namespace tl::vision {

namespace {

/// SplitMix64: a small, fast random stream for the search (seeded per band and pass).
struct SearchRandom {
    std::uint64_t state;
    std::uint32_t next() {
        std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
        return std::uint32_t((z ^ (z >> 31)) >> 32);
    }
    /// Uniform in [−r, r].
    int within(int r) { return int(next() % std::uint32_t(2 * r + 1)) - r; }
};

/// One pyramid level: pixels, hole, sources, and the patch centres that may be copied from.
struct Level {
    int w = 0, h = 0, c = 0;
    std::vector<float> img;           // w·h·c
    std::vector<std::uint8_t> hole;   // 1: to fill
    std::vector<std::uint8_t> source; // 1: may be copied from (never in the hole)
    std::vector<std::uint8_t> ignore; // 1: neither (another object's pixels): left out of distances
    std::vector<std::uint8_t> centreOk;  // 1: the patch around it lies wholly on sources
    std::vector<int> centres;         // the centres with centreOk, as indices
};

/// Whether the (2r + 1)² window around each pixel holds `want` set pixels of `m` (all: want =
/// the window's area; any: want = 1), by a summed-area table; centres within r of the border are 0.
std::vector<std::uint8_t> windowHolds(const std::vector<std::uint8_t>& m, int w, int h, int r, bool all) {
    std::vector<int> sat(std::size_t(w + 1) * (h + 1), 0);
    for (int y = 0; y < h; ++y) {
        int run = 0;
        for (int x = 0; x < w; ++x) {
            run += m[std::size_t(y) * w + x];
            sat[std::size_t(y + 1) * (w + 1) + x + 1] = sat[std::size_t(y) * (w + 1) + x + 1] + run;
        }
    }
    const int area = (2 * r + 1) * (2 * r + 1);
    std::vector<std::uint8_t> out(std::size_t(w) * h, 0);
    for (int y = r; y < h - r; ++y)
        for (int x = r; x < w - r; ++x) {
            const int s = sat[std::size_t(y + r + 1) * (w + 1) + x + r + 1] - sat[std::size_t(y - r) * (w + 1) + x + r + 1] -
                          sat[std::size_t(y + r + 1) * (w + 1) + x - r] + sat[std::size_t(y - r) * (w + 1) + x - r];
            out[std::size_t(y) * w + x] = all ? s == area : s > 0;
        }
    return out;
}

void findCentres(Level& L, int r) {
    L.centreOk = windowHolds(L.source, L.w, L.h, r, true);
    L.centres.clear();
    for (int i = 0; i < L.w * L.h; ++i)
        if (L.centreOk[std::size_t(i)]) L.centres.push_back(i);
}

Level halve(const Level& f, int r) {
    Level L;
    L.w = (f.w + 1) / 2;
    L.h = (f.h + 1) / 2;
    L.c = f.c;
    L.img.assign(std::size_t(L.w) * L.h * L.c, 0.0f);
    L.hole.assign(std::size_t(L.w) * L.h, 0);
    L.source.assign(std::size_t(L.w) * L.h, 0);
    L.ignore.assign(std::size_t(L.w) * L.h, 0);
    for (int y = 0; y < L.h; ++y)
        for (int x = 0; x < L.w; ++x) {
            int known = 0, children = 0;
            bool anyHole = false, allSource = true;
            float sum[4] = {0, 0, 0, 0};
            for (int dy = 0; dy < 2; ++dy)
                for (int dx = 0; dx < 2; ++dx) {
                    const int fx = 2 * x + dx, fy = 2 * y + dy;
                    if (fx >= f.w || fy >= f.h) continue;
                    ++children;
                    const std::size_t i = std::size_t(fy) * f.w + fx;
                    anyHole |= f.hole[i] != 0;
                    allSource &= f.source[i] != 0;
                    if (f.hole[i]) continue;
                    ++known;
                    for (int k = 0; k < f.c; ++k) sum[k] += f.img[i * f.c + k];
                }
            const std::size_t j = std::size_t(y) * L.w + x;
            L.hole[j] = anyHole;
            L.source[j] = allSource && !anyHole && children > 0;
            L.ignore[j] = !L.hole[j] && !L.source[j];
            if (known > 0)
                for (int k = 0; k < L.c; ++k) L.img[j * L.c + k] = sum[k] / known;
        }
    findCentres(L, r);
    return L;
}

/// How deep the hole is: the largest distance from a hole pixel to a pixel outside it.
float holeDepth(const Level& L) {
    cv::Mat m(L.h, L.w, CV_8U);
    for (int i = 0; i < L.w * L.h; ++i) m.data[i] = L.hole[std::size_t(i)] ? 255 : 0;
    cv::Mat d;
    cv::distanceTransform(m, d, cv::DIST_L2, 3);
    double mx = 0;
    cv::minMaxLoc(d, nullptr, &mx);
    return float(mx);
}

/// The coarsest start: every hole pixel the mean of its 4-neighbours that are sources or filled
/// already, ring by ring (ignored pixels give nothing and get nothing).
void fillFromBorder(Level& L) {
    std::vector<std::uint8_t> known(L.hole.size());
    for (std::size_t i = 0; i < known.size(); ++i) known[i] = L.source[i];
    bool any = true;
    while (any) {
        any = false;
        std::vector<std::uint8_t> next = known;
        for (int y = 0; y < L.h; ++y)
            for (int x = 0; x < L.w; ++x) {
                const std::size_t i = std::size_t(y) * L.w + x;
                if (known[i] || !L.hole[i]) continue;
                float sum[4] = {0, 0, 0, 0};
                int n = 0;
                const int nx[4] = {x - 1, x + 1, x, x}, ny[4] = {y, y, y - 1, y + 1};
                for (int k = 0; k < 4; ++k) {
                    if (nx[k] < 0 || ny[k] < 0 || nx[k] >= L.w || ny[k] >= L.h) continue;
                    const std::size_t j = std::size_t(ny[k]) * L.w + nx[k];
                    if (!known[j]) continue;
                    for (int ch = 0; ch < L.c; ++ch) sum[ch] += L.img[j * L.c + ch];
                    ++n;
                }
                if (n == 0) continue;
                for (int ch = 0; ch < L.c; ++ch) L.img[i * L.c + ch] = sum[ch] / n;
                next[i] = 1;
                any = true;
            }
        known.swap(next);
    }
}

/// The nearest-patch field of one level: for each target centre (a patch touching the hole), the
/// source centre it copies and their distance.
class PatchField {
public:
    PatchField(Level& L, int r, std::mt19937& rng) : m_L(L), m_r(r), m_rng(rng) {
        const std::vector<std::uint8_t> touches = windowHolds(L.hole, L.w, L.h, r, false);
        m_targetAt.assign(std::size_t(L.w) * L.h, -1);
        for (int i = 0; i < L.w * L.h; ++i)
            if (touches[std::size_t(i)]) {
                m_targetAt[std::size_t(i)] = int(m_targets.size());
                m_targets.push_back(i);
            }
        m_match.assign(m_targets.size(), -1);
        m_dist.assign(m_targets.size(), std::numeric_limits<float>::max());
    }

    /// Random matches (the coarsest level), or matches from the coarser level doubled.
    void start(const PatchField* coarser) {
        std::uniform_int_distribution<std::size_t> pick(0, m_L.centres.size() - 1);
        for (std::size_t t = 0; t < m_targets.size(); ++t) {
            int q = -1;
            if (coarser) {
                const int px = m_targets[t] % m_L.w, py = m_targets[t] / m_L.w;
                const int cq = coarser->matchNear(px / 2, py / 2);
                if (cq >= 0) {
                    const int qx = 2 * (cq % coarser->m_L.w) + px % 2, qy = 2 * (cq / coarser->m_L.w) + py % 2;
                    if (qx < m_L.w && qy < m_L.h && m_L.centreOk[std::size_t(qy) * m_L.w + qx]) q = qy * m_L.w + qx;
                }
            }
            m_match[t] = q >= 0 ? q : m_L.centres[pick(m_rng)];
        }
    }

    /// One PatchMatch pass: propagation from the scan's previous neighbours, then random search.
    /// Bands of kBandRows rows run in parallel, each in scan order; a neighbour in another band
    /// is read as it was when the pass began, and each band has its own random stream (seeded by
    /// pass and band), so the result never depends on the thread count or timing.
    void search(bool forward, std::uint32_t passSeed, int searchRadius) {
        const std::vector<int> before = m_match;
        const int bands = (m_L.h + kBandRows - 1) / kBandRows;
        parallelFor(bands, [&](int b0, int b1) {
            for (int b = b0; b < b1; ++b) {
                const int band = forward ? b : bands - 1 - b;
                SearchRandom rng{(std::uint64_t(passSeed) << 32) ^ std::uint64_t(band) * 0x2545F4914F6CDD1Dull};
                const int y0 = band * kBandRows, y1 = std::min(m_L.h, y0 + kBandRows);
                for (int yy = 0; yy < y1 - y0; ++yy) {
                    const int y = forward ? y0 + yy : y1 - 1 - yy;
                    for (int xx = 0; xx < m_L.w; ++xx) {
                        const int x = forward ? xx : m_L.w - 1 - xx;
                        const int t = m_targetAt[std::size_t(y) * m_L.w + x];
                        if (t >= 0) improve(t, forward, y0, y1, before, searchRadius, rng);
                    }
                }
            }
        });
    }

    /// Distances again (the hole's pixels changed).
    void measure() {
        parallelFor(int(m_targets.size()), [&](int b, int e) {
            for (int t = b; t < e; ++t)
                m_dist[std::size_t(t)] = distance(m_targets[std::size_t(t)], m_match[std::size_t(t)], std::numeric_limits<float>::max());
        });
    }

    /// Every hole pixel from the patches over it, weighted by how well each fits (gathered per
    /// pixel, so rows run in parallel).
    void vote() {
        const std::vector<float> weightOf = patchWeights();
        std::vector<float> out(m_L.img.size());
        const int c = m_L.c;
        parallelFor(m_L.h, [&](int y0, int y1) {
            for (int y = y0; y < y1; ++y)
                for (int x = 0; x < m_L.w; ++x) {
                    const std::size_t i = std::size_t(y) * m_L.w + x;
                    if (m_L.hole[i] && !gather(x, y, weightOf, &out[i * c]))
                        for (int k = 0; k < c; ++k) out[i * c + k] = m_L.img[i * c + k];
                }
        });
        for (std::size_t i = 0; i < m_L.hole.size(); ++i)
            if (m_L.hole[i])
                for (int k = 0; k < c; ++k) m_L.img[i * c + k] = out[i * c + k];
    }

    /// What the patches say of the source pixels next to the hole (4-neighbours of a hole
    /// pixel), weighted as in vote(); pixels no patch covers keep their own value. `out` holds
    /// the level's pixels and gets the predictions.
    void predictRing(std::vector<float>& out) const {
        const std::vector<float> weightOf = patchWeights();
        const int c = m_L.c;
        parallelFor(m_L.h, [&](int y0, int y1) {
            for (int y = y0; y < y1; ++y)
                for (int x = 0; x < m_L.w; ++x) {
                    const std::size_t i = std::size_t(y) * m_L.w + x;
                    if (!m_L.source[i]) continue;
                    const bool ring = (x > 0 && m_L.hole[i - 1]) || (x + 1 < m_L.w && m_L.hole[i + 1]) ||
                                      (y > 0 && m_L.hole[i - std::size_t(m_L.w)]) || (y + 1 < m_L.h && m_L.hole[i + std::size_t(m_L.w)]);
                    if (ring) gather(x, y, weightOf, &out[i * c]);
                }
        });
    }

    /// The match of the target at (x, y), or of a target next to it; −1 when none is near.
    int matchNear(int x, int y) const {
        for (int rr = 0; rr <= 1; ++rr)
            for (int dy = -rr; dy <= rr; ++dy)
                for (int dx = -rr; dx <= rr; ++dx) {
                    const int nx = x + dx, ny = y + dy;
                    if (nx < 0 || ny < 0 || nx >= m_L.w || ny >= m_L.h) continue;
                    const int t = m_targetAt[std::size_t(ny) * m_L.w + nx];
                    if (t >= 0) return m_match[std::size_t(t)] - dy * m_L.w - dx;
                }
        return -1;
    }

private:
    static constexpr int kBandRows = 16;

    /// Each target patch's vote weight, exp(−d / 2σ²) with σ² the median distance: the patches
    /// that fit best decide.
    std::vector<float> patchWeights() const {
        std::vector<float> d = m_dist;
        std::nth_element(d.begin(), d.begin() + std::ptrdiff_t(d.size() / 2), d.end());
        const float sigma2 = std::max(d[d.size() / 2], 1e-8f);
        std::vector<float> w(m_targets.size());
        for (std::size_t t = 0; t < m_targets.size(); ++t) w[t] = std::exp(-m_dist[t] / (2.0f * sigma2)) + 1e-12f;
        return w;
    }

    /// The weighted mean of what the target patches over pixel (x, y) copy there, into `out`
    /// (c values); false (and `out` untouched) when no patch covers it.
    bool gather(int x, int y, const std::vector<float>& weightOf, float* out) const {
        const int c = m_L.c;
        float acc[4] = {0, 0, 0, 0}, weight = 0;
        for (int dy = -m_r; dy <= m_r; ++dy)
            for (int dx = -m_r; dx <= m_r; ++dx) {
                const int px = x - dx, py = y - dy;  // the patch centre whose (dx, dy) is this pixel
                if (px < 0 || py < 0 || px >= m_L.w || py >= m_L.h) continue;
                const int t = m_targetAt[std::size_t(py) * m_L.w + px];
                if (t < 0) continue;
                const float wgt = weightOf[std::size_t(t)];
                const std::size_t src = std::size_t(m_match[std::size_t(t)] + dy * m_L.w + dx);
                for (int k = 0; k < c; ++k) acc[k] += wgt * m_L.img[src * c + k];
                weight += wgt;
            }
        if (weight <= 0) return false;
        for (int k = 0; k < c; ++k) out[k] = acc[k] / weight;
        return true;
    }

    /// Propagation and random search for target t, in a band of rows [y0, y1): neighbours in the
    /// band as they are now, others as `before`.
    void improve(int t, bool forward, int y0, int y1, const std::vector<int>& before, int searchRadius, SearchRandom& rng) {
        const int step = forward ? 1 : -1;
        const int p = m_targets[std::size_t(t)];
        const int px = p % m_L.w, py = p / m_L.w;
        int& best = m_match[std::size_t(t)];
        float& bestD = m_dist[std::size_t(t)];
        const auto tryCentre = [&](int qx, int qy) {
            if (qx < m_r || qy < m_r || qx >= m_L.w - m_r || qy >= m_L.h - m_r) return;
            const int q = qy * m_L.w + qx;
            if (q == best || !m_L.centreOk[std::size_t(q)]) return;
            const float d = distance(p, q, bestD);
            if (d < bestD) best = q, bestD = d;
        };
        for (const auto& [dx, dy] : {std::pair{step, 0}, std::pair{0, step}}) {
            const int nx = px - dx, ny = py - dy;
            if (nx < 0 || ny < 0 || nx >= m_L.w || ny >= m_L.h) continue;
            const int nt = m_targetAt[std::size_t(ny) * m_L.w + nx];
            if (nt < 0) continue;
            const int nq = ny >= y0 && ny < y1 ? m_match[std::size_t(nt)] : before[std::size_t(nt)];
            tryCentre(nq % m_L.w + dx, nq / m_L.w + dy);
        }
        for (int radius = searchRadius; radius >= 1; radius /= 2) {
            const int ox = rng.within(radius), oy = rng.within(radius);
            tryCentre(best % m_L.w + ox, best / m_L.w + oy);
        }
    }

    /// Sum of squared differences of the patches at centres p and q, over the target patch's
    /// pixels that are not ignored; stops past `bound`.
    float distance(int p, int q, float bound) const {
        const int c = m_L.c, n = 2 * m_r + 1;
        float sum = 0;
        for (int dy = -m_r; dy <= m_r; ++dy) {
            const std::size_t row = std::size_t(p + dy * m_L.w - m_r);
            const float* a = m_L.img.data() + row * c;
            const float* b = m_L.img.data() + std::size_t(q + dy * m_L.w - m_r) * c;
            const std::uint8_t* skip = m_L.ignore.data() + row;
            for (int i = 0; i < n; ++i) {
                if (skip[i]) continue;
                for (int k = 0; k < c; ++k) {
                    const float e = a[i * c + k] - b[i * c + k];
                    sum += e * e;
                }
            }
            if (sum >= bound) return sum;
        }
        return sum;
    }

    Level& m_L;
    int m_r;
    std::mt19937& m_rng;
    std::vector<int> m_targets, m_targetAt, m_match;
    std::vector<float> m_dist;
};

}  // namespace

Status patchInpaint(ImageView image, ConstImageView hole, ConstImageView source, const PatchInpaintParams& params,
                    Progress& progress) {
    const int w = image.width(), h = image.height(), c = image.channels(), r = std::max(1, params.patchRadius);
    if (image.type() != PixelType::Float || c < 1 || c > 4)
        return Error::internal("patchInpaint: the image must be Float with 1 to 4 channels.");
    if (hole.width() != w || hole.height() != h || source.width() != w || source.height() != h ||
        hole.type() != PixelType::U8 || source.type() != PixelType::U8)
        return Error::internal("patchInpaint: the hole and source masks must be U8 and the image's size.");
    std::vector<Level> levels(1);
    Level& L0 = levels[0];  // valid until the pyramid grows
    L0.w = w;
    L0.h = h;
    L0.c = c;
    L0.img.resize(std::size_t(w) * h * c);
    L0.hole.resize(std::size_t(w) * h);
    L0.source.resize(std::size_t(w) * h);
    L0.ignore.resize(std::size_t(w) * h);
    bool anyHole = false;
    for (int y = 0; y < h; ++y) {
        const float* in = image.row<float>(y);
        std::copy(in, in + std::size_t(w) * c, L0.img.begin() + std::ptrdiff_t(std::size_t(y) * w * c));
        for (int x = 0; x < w; ++x) {
            const std::size_t i = std::size_t(y) * w + x;
            L0.hole[i] = hole.at<std::uint8_t>(x, y) > 127;
            L0.source[i] = !L0.hole[i] && source.at<std::uint8_t>(x, y) > 127;
            L0.ignore[i] = !L0.hole[i] && !L0.source[i];
            anyHole |= L0.hole[i] != 0;
        }
    }
    if (!anyHole) return {};
    findCentres(L0, r);
    if (L0.centres.empty())
        return Error::badInput("the area around the hole has no " + std::to_string(2 * r + 1) + "-pixel patch to fill it from.");
    while (holeDepth(levels.back()) > float(params.deepestCoarsePx)) {
        Level next = halve(levels.back(), r);
        if (next.w < 2 * r + 1 || next.h < 2 * r + 1 || next.centres.size() < 16) break;
        levels.push_back(std::move(next));
    }

    std::mt19937 rng(params.seed);
    std::unique_ptr<PatchField> coarser;
    const int top = int(levels.size()) - 1;
    for (int l = top; l >= 0; --l) {
        Level& L = levels[std::size_t(l)];
        if (l == top) {
            fillFromBorder(L);
        } else {
            // The hole starts as the coarser level's fill, each pixel its parent's.
            const Level& C = levels[std::size_t(l + 1)];
            for (int y = 0; y < L.h; ++y)
                for (int x = 0; x < L.w; ++x) {
                    const std::size_t i = std::size_t(y) * L.w + x;
                    if (!L.hole[i]) continue;
                    const std::size_t j = std::size_t(y / 2) * C.w + x / 2;
                    for (int k = 0; k < c; ++k) L.img[i * c + k] = C.img[j * c + k];
                }
        }
        auto field = std::make_unique<PatchField>(L, r, rng);
        field->start(coarser.get());
        const int rounds = l == top ? 2 * params.iterations : l == 0 ? params.finestIterations : params.iterations;
        for (int it = 0; it < rounds; ++it) {
            field->measure();
            const std::uint32_t pass = params.seed ^ std::uint32_t(l * 1000 + it) * 7919u;
            // The coarsest level searches the whole image; finer ones refine what came up.
            const int radius = l == top ? std::max(L.w, L.h) : std::min(std::max(L.w, L.h), params.refineRadiusPx);
            field->search(it % 2 == 0, pass, radius);
            field->search(it % 2 != 0, pass + 1, radius);
            field->vote();
            if (!progress.step("patch fill", double(top - l) + double(it + 1) / rounds, double(top + 1))) return Error::cancelled();
        }
        coarser = std::move(field);
    }
    Level& full = levels[0];  // (L0 went with the vector's growth)
    if (params.blendSeams) {
        // The fill continues what the patches say the border is; where that differs from the
        // border itself, a guided Poisson solve spreads the difference smoothly into the hole.
        std::vector<float> guide = full.img;
        coarser->predictRing(guide);
        Image guideImage(w, h, c, PixelType::Float), known(w, h, c, PixelType::Float), mask(w, h, 1, PixelType::U8);
        for (int y = 0; y < h; ++y) {
            std::copy_n(guide.begin() + std::ptrdiff_t(std::size_t(y) * w * c), std::size_t(w) * c, guideImage.row<float>(y));
            std::copy_n(full.img.begin() + std::ptrdiff_t(std::size_t(y) * w * c), std::size_t(w) * c, known.row<float>(y));
            for (int x = 0; x < w; ++x) mask.at<std::uint8_t>(x, y) = full.hole[std::size_t(y) * w + x] ? 255 : 0;
        }
        auto blended = solvers::poissonFill(known.view(), mask.view(), guideImage.view(), {}, progress);
        if (!blended) return blended.error();
        for (int y = 0; y < h; ++y)
            std::copy_n(blended->row<float>(y), std::size_t(w) * c, full.img.begin() + std::ptrdiff_t(std::size_t(y) * w * c));
    }
    for (int y = 0; y < h; ++y) {
        float* out = image.row<float>(y);
        for (int x = 0; x < w; ++x) {
            const std::size_t i = std::size_t(y) * w + x;
            if (full.hole[i])
                for (int k = 0; k < c; ++k) out[std::size_t(x) * c + k] = full.img[i * c + k];
        }
    }
    return {};
}

}  // namespace tl::vision
