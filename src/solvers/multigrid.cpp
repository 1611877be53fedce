#include "solvers/multigrid.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <optional>
#include <utility>
#include <vector>

#include "core/parallel.h"

namespace tl::solvers::mg {

namespace {

/// parallelFor over rows, or a plain loop for a grid too small to be worth waking the pool for
/// (the coarse levels: on a busy machine a wake-up costs more than their work). Rows are
/// independent in every caller, so the result does not depend on the split.
template <class Body>
void forRows(int rows, std::size_t cellsPerRow, Body&& body) {
    if (std::size_t(rows) * cellsPerRow < 16384) {
        body(0, rows);
        return;
    }
    parallelFor(rows, body);
}

// ---- the coarse-to-fine pass (dissertation 4.3.4) -------------------------------------------

enum Dir { kLeft = 0, kRight = 1, kTop = 2, kBottom = 3 };

/// One level above the finest: per cell a fixed flag, the four directional influences
/// (infl[(cell * 4 + dir) * C + c], what the cell emits towards -x, +x, -y, +y) and two value
/// buffers for Jacobi (fixed cells hold the mean of their influences in both).
template <int C>
struct InfluenceLevel {
    int w = 0, h = 0;
    // Not zero-filled: every cell is written before it is read (downsample writes fixed and the
    // constraint cells' values, upsample or the smallest level's start the free ones).
    std::unique_ptr<std::uint8_t[]> fixed;
    std::unique_ptr<float[]> infl, a, b;
    void resize(int width, int height) {
        w = width;
        h = height;
        const std::size_t n = std::size_t(w) * h;
        fixed.reset(new std::uint8_t[n]);
        infl.reset(new float[n * 4 * C]);
        a.reset(new float[n * C]);
        b.reset(new float[n * C]);
    }
};

/// The weighting rule of Fig. 4.6 for one direction: each of the two rows (or columns) facing
/// the edge contributes its near cell with weight 1 when that is a constraint, else its far cell
/// with weight 0.5, else nothing; the influence is the weighted mean. Pointers are null where a
/// cell holds no constraint.
template <int C>
inline void combine(const float* nearA, const float* farA, const float* nearB, const float* farB, float* out) {
    const float* pa = nearA ? nearA : farA;
    const float* pb = nearB ? nearB : farB;
    const float wa = nearA ? 1.0f : (farA ? 0.5f : 0.0f);
    const float wb = nearB ? 1.0f : (farB ? 0.5f : 0.0f);
    const float inv = 1.0f / (wa + wb);  // the block holds a constraint, so wa + wb > 0
    for (int c = 0; c < C; ++c) {
        const float va = pa ? wa * pa[c] : 0.0f;
        const float vb = pb ? wb * pb[c] : 0.0f;
        out[c] = (va + vb) * inv;
    }
}

/// Collapse 2 × 2 blocks of a finer level into `out`. get(x, y, dir) is the influence a finer
/// cell emits in a direction, or null when the cell is outside or holds no constraint.
template <int C, class Get>
void downsample(Get get, InfluenceLevel<C>& out) {
    forRows(out.h, out.w, [&](int j0, int j1) {
        for (int j = j0; j < j1; ++j) {
            for (int i = 0; i < out.w; ++i) {
                const int x0 = 2 * i, x1 = 2 * i + 1, y0 = 2 * j, y1 = 2 * j + 1;
                const std::size_t cell = std::size_t(j) * out.w + i;
                if (!get(x0, y0, kLeft) && !get(x1, y0, kLeft) && !get(x0, y1, kLeft) && !get(x1, y1, kLeft)) {
                    out.fixed[cell] = 0;
                    continue;
                }
                out.fixed[cell] = 1;
                float* I = &out.infl[cell * 4 * C];
                combine<C>(get(x0, y0, kLeft), get(x1, y0, kLeft), get(x0, y1, kLeft), get(x1, y1, kLeft), I + kLeft * C);
                combine<C>(get(x1, y0, kRight), get(x0, y0, kRight), get(x1, y1, kRight), get(x0, y1, kRight),
                           I + kRight * C);
                combine<C>(get(x0, y0, kTop), get(x0, y1, kTop), get(x1, y0, kTop), get(x1, y1, kTop), I + kTop * C);
                combine<C>(get(x0, y1, kBottom), get(x0, y0, kBottom), get(x1, y1, kBottom), get(x1, y0, kBottom),
                           I + kBottom * C);
                for (int c = 0; c < C; ++c) {
                    const float m = 0.25f * (I[c] + I[C + c] + I[2 * C + c] + I[3 * C + c]);
                    out.a[cell * C + c] = m;
                    out.b[cell * C + c] = m;
                }
            }
        }
    });
}

/// Jacobi on a coarse level: a free cell becomes the mean of what its four neighbours show it —
/// a constraint's influence facing it, else the neighbour's value; outside the image, its own
/// value (zero flux). The result ends in lvl.a.
template <int C>
void jacobiCoarse(InfluenceLevel<C>& lvl, int iterations) {
    const int w = lvl.w, h = lvl.h;
    for (int it = 0; it < iterations; ++it) {
        const float* src = lvl.a.get();
        float* dst = lvl.b.get();
        const std::uint8_t* fx = lvl.fixed.get();
        const float* infl = lvl.infl.get();
        forRows(h, w, [&](int y0, int y1) {
            for (int y = y0; y < y1; ++y) {
                for (int x = 0; x < w; ++x) {
                    const std::size_t cell = std::size_t(y) * w + x;
                    if (fx[cell]) continue;
                    const float* self = src + cell * C;
                    auto look = [&](bool inside, std::size_t n, int dir) -> const float* {
                        if (!inside) return self;
                        return fx[n] ? infl + (n * 4 + dir) * C : src + n * C;
                    };
                    const float* l = look(x > 0, cell - 1, kRight);
                    const float* r = look(x < w - 1, cell + 1, kLeft);
                    const float* t = look(y > 0, cell - w, kBottom);
                    const float* b = look(y < h - 1, cell + w, kTop);
                    for (int c = 0; c < C; ++c) dst[cell * C + c] = 0.25f * ((l[c] + r[c]) + (t[c] + b[c]));
                }
            }
        });
        std::swap(lvl.a, lvl.b);
    }
}

/// The value a free child (x, y) of a coarse cell starts from (replication): the parent's value,
/// or, when the parent is a constraint block, the mean of the two influences it emits towards
/// the child's corner (not of all four: the far ones may come from a region the child is walled
/// off from, e.g. the inside of an enclosing stroke).
template <int C>
inline void parentValue(const InfluenceLevel<C>& parent, int x, int y, float* out) {
    const std::size_t pc = std::size_t(y / 2) * parent.w + x / 2;
    if (!parent.fixed[pc]) {
        for (int c = 0; c < C; ++c) out[c] = parent.a[pc * C + c];
        return;
    }
    const float* h = parent.infl.get() + (pc * 4 + ((x & 1) ? kRight : kLeft)) * C;
    const float* v = parent.infl.get() + (pc * 4 + ((y & 1) ? kBottom : kTop)) * C;
    for (int c = 0; c < C; ++c) out[c] = 0.5f * (h[c] + v[c]);
}

/// Free cells of a coarse level take their parent's value.
template <int C>
void upsampleCoarse(const InfluenceLevel<C>& parent, InfluenceLevel<C>& lvl) {
    forRows(lvl.h, lvl.w, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y)
            for (int x = 0; x < lvl.w; ++x) {
                const std::size_t cell = std::size_t(y) * lvl.w + x;
                if (!lvl.fixed[cell]) parentValue<C>(parent, x, y, &lvl.a[cell * C]);
            }
    });
}

/// One row of Jacobi on the finest level: free pixels become the mean of their four neighbours
/// (a pixel outside the image reads as the pixel itself: s for the row, up/dn may alias s),
/// constraints are copied.
template <int C>
inline void jacobiRow(const float* s, const float* up, const float* dn, float* d, const std::uint8_t* f, int w) {
    auto edge = [&](int x) {
        const float* l = s + std::max(x - 1, 0) * C;
        const float* r = s + std::min(x + 1, w - 1) * C;
        for (int c = 0; c < C; ++c)
            d[x * C + c] = f[x] ? s[x * C + c] : 0.25f * ((l[c] + r[c]) + (up[x * C + c] + dn[x * C + c]));
    };
    edge(0);
    for (int x = 1; x < w - 1; ++x) {
        const bool keep = f[x] != 0;
        for (int c = 0; c < C; ++c) {
            const int k = x * C + c;
            const float avg = 0.25f * ((s[k - C] + s[k + C]) + (up[k] + dn[k]));
            d[k] = keep ? s[k] : avg;
        }
    }
    if (w > 1) edge(w - 1);
}

template <int C>
void jacobiFine(const float* src, std::ptrdiff_t ss, float* dst, std::ptrdiff_t ds, const std::uint8_t* fixed, int w,
                int h) {
    forRows(h, w, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y) {
            const float* s = src + y * ss;
            jacobiRow<C>(s, y > 0 ? s - ss : s, y < h - 1 ? s + ss : s, dst + y * ds, fixed + std::size_t(y) * w, w);
        }
    });
}

/// The first Jacobi iteration of the finest level on the field upsampled from level 1, without
/// writing the upsampled field: each chunk of rows builds the upsampled rows it reads (the
/// constraint where there is one, else parentValue) in a three-row window.
template <int C>
void jacobiFineFromParent(const Field& f, const InfluenceLevel<C>& parent, float* dst, std::ptrdiff_t ds) {
    const int w = f.width, h = f.height;
    const std::size_t rowFloats = std::size_t(w) * C;
    forRows(h, w, [&](int y0, int y1) {
        std::unique_ptr<float[]> window(new float[3 * rowFloats]);  // once per chunk, not per pixel
        auto fill = [&](int yy, float* out) {
            const std::uint8_t* fr = f.fixed + std::size_t(yy) * w;
            const float* row = f.data + yy * f.stride;
            for (int x = 0; x < w; ++x) {
                if (fr[x])
                    for (int c = 0; c < C; ++c) out[x * C + c] = row[x * C + c];
                else
                    parentValue<C>(parent, x, yy, out + x * C);
            }
        };
        float* rows[3] = {window.get(), window.get() + rowFloats, window.get() + 2 * rowFloats};  // y-1, y, y+1
        fill(y0, rows[1]);
        if (y0 > 0) fill(y0 - 1, rows[0]);
        for (int y = y0; y < y1; ++y) {
            if (y + 1 < h) fill(y + 1, rows[2]);
            const float* up = y > 0 ? rows[0] : rows[1];
            const float* dn = y + 1 < h ? rows[2] : rows[1];
            jacobiRow<C>(rows[1], up, dn, dst + y * ds, f.fixed + std::size_t(y) * w, w);
            std::swap(rows[0], rows[1]);
            std::swap(rows[1], rows[2]);
        }
    });
}

template <int C>
bool pass(const Field& f, const PassSettings& s, Progress& progress) {
    const int w = f.width, h = f.height;
    auto iterationsFor = [&](int lw, int lh) { return std::max(lw, lh) <= s.smallSize ? s.jacobiSmall : s.jacobiLarge; };

    // Levels 1…L: halve (rounding up) until 2 × 2.
    std::vector<InfluenceLevel<C>> levels;
    {
        int lw = w, lh = h;
        while (lw > 2 || lh > 2) {
            lw = (lw + 1) / 2;
            lh = (lh + 1) / 2;
            levels.emplace_back();
            levels.back().resize(lw, lh);
        }
    }
    const int total = int(levels.size()) * 2 + 1;
    int done = 0;

    for (std::size_t l = 0; l < levels.size(); ++l) {
        if (l == 0) {
            auto get = [&](int x, int y, int) -> const float* {
                if (x >= w || y >= h || !f.fixed[std::size_t(y) * w + x]) return nullptr;
                return f.data + y * f.stride + x * C;
            };
            downsample<C>(get, levels[0]);
        } else {
            const InfluenceLevel<C>& fine = levels[l - 1];
            auto get = [&](int x, int y, int dir) -> const float* {
                if (x >= fine.w || y >= fine.h) return nullptr;
                const std::size_t cell = std::size_t(y) * fine.w + x;
                return fine.fixed[cell] ? fine.infl.get() + (cell * 4 + dir) * C : nullptr;
            };
            downsample<C>(get, levels[l]);
        }
        if (!progress.step("diffusion", ++done, total)) return false;
    }

    // The smallest level (at most 2 × 2): relax to convergence from zero.
    if (!levels.empty()) {
        InfluenceLevel<C>& top = levels.back();
        for (std::size_t cell = 0; cell < std::size_t(top.w) * top.h; ++cell)
            if (!top.fixed[cell])
                for (int c = 0; c < C; ++c) top.a[cell * C + c] = 0.0f;
        jacobiCoarse<C>(top, 64);
        for (std::size_t l = levels.size() - 1; l-- > 0;) {
            upsampleCoarse<C>(levels[l + 1], levels[l]);
            jacobiCoarse<C>(levels[l], iterationsFor(levels[l].w, levels[l].h));
            if (!progress.step("diffusion", ++done, total)) return false;
        }
    }

    // The finest level: replicate level 1 into the free pixels, then Jacobi. The replication is
    // folded into the first iteration, which reads the upsampled values where it needs them, so
    // the full-resolution field is written once per iteration and not once more for upsampling.
    int iterations = iterationsFor(w, h);
    const std::ptrdiff_t ss = std::ptrdiff_t(w) * C;
    std::unique_ptr<float[]> scratch;
    if (iterations > 0 || levels.empty()) scratch.reset(new float[std::size_t(w) * h * C]);
    if (!levels.empty() && iterations > 0) {
        jacobiFineFromParent<C>(f, levels[0], scratch.get(), ss);
    } else if (!levels.empty()) {
        const InfluenceLevel<C>& parent = levels[0];
        forRows(h, w, [&](int y0, int y1) {
            for (int y = y0; y < y1; ++y) {
                float* row = f.data + y * f.stride;
                const std::uint8_t* fr = f.fixed + std::size_t(y) * w;
                for (int x = 0; x < w; ++x)
                    if (!fr[x]) parentValue<C>(parent, x, y, row + x * C);
            }
        });
    } else {
        // A field of at most 2 × 2 is its own smallest level: relax from zero.
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x)
                if (!f.fixed[std::size_t(y) * w + x])
                    for (int c = 0; c < C; ++c) f.data[y * f.stride + x * C + c] = 0.0f;
        iterations = 64;
        jacobiFine<C>(f.data, f.stride, scratch.get(), ss, f.fixed, w, h);
    }
    // Iteration 0 is in scratch; the others alternate.
    for (int it = 1; it < iterations; ++it) {
        if (it % 2 == 1)
            jacobiFine<C>(scratch.get(), ss, f.data, f.stride, f.fixed, w, h);
        else
            jacobiFine<C>(f.data, f.stride, scratch.get(), ss, f.fixed, w, h);
    }
    if (iterations % 2 == 1)
        forRows(h, w, [&](int y0, int y1) {
            for (int y = y0; y < y1; ++y) std::copy_n(scratch.get() + y * ss, std::size_t(w) * C, f.data + y * f.stride);
        });
    return progress.step("diffusion", ++done, total);
}

// ---- residual-correction V-cycles -----------------------------------------------------------

/// One grid of the V-cycle hierarchy: v (the unknown: the solution on the finest grid, the
/// correction on coarser ones), rhs, fixed flags, ε scaled to the grid's spacing.
struct Grid {
    float* v = nullptr;
    std::ptrdiff_t vs = 0;
    const float* rhs = nullptr;  // null: 0
    std::ptrdiff_t rs = 0;
    const std::uint8_t* fixed = nullptr;
    int w = 0, h = 0;
    float eps = 0.0f;
};

template <int C>
inline void neighbourSum(const Grid& g, int x, int y, float* acc, int& n) {
    const float* row = g.v + y * g.vs;
    n = 0;
    if (x > 0) {
        for (int c = 0; c < C; ++c) acc[c] += row[(x - 1) * C + c];
        ++n;
    }
    if (x < g.w - 1) {
        for (int c = 0; c < C; ++c) acc[c] += row[(x + 1) * C + c];
        ++n;
    }
    if (y > 0) {
        for (int c = 0; c < C; ++c) acc[c] += row[x * C + c - g.vs];
        ++n;
    }
    if (y < g.h - 1) {
        for (int c = 0; c < C; ++c) acc[c] += row[x * C + c + g.vs];
        ++n;
    }
}

/// Red-black Gauss–Seidel: u_p = (rhs_p + Σ u_q) / (n_p + ε) on free cells, red (x + y even)
/// then black; `reverse` sweeps black then red (the adjoint order, for a symmetric V-cycle).
template <int C>
void smooth(const Grid& g, int sweeps, bool reverse = false) {
    for (int s = 0; s < sweeps; ++s)
        for (int pass = 0; pass < 2; ++pass)
            forRows(g.h, g.w, [&, color = reverse ? 1 - pass : pass](int y0, int y1) {
                for (int y = y0; y < y1; ++y) {
                    const std::uint8_t* fr = g.fixed + std::size_t(y) * g.w;
                    const float* rr = g.rhs ? g.rhs + y * g.rs : nullptr;
                    float* row = g.v + y * g.vs;
                    for (int x = (y + color) & 1; x < g.w; x += 2) {
                        if (fr[x]) continue;
                        float acc[C];
                        for (int c = 0; c < C; ++c) acc[c] = rr ? rr[x * C + c] : 0.0f;
                        int n = 0;
                        neighbourSum<C>(g, x, y, acc, n);
                        const float den = float(n) + g.eps;
                        if (den <= 0.0f) continue;
                        const float inv = 1.0f / den;
                        for (int c = 0; c < C; ++c) row[x * C + c] = acc[c] * inv;
                    }
                }
            });
}

/// r = rhs − A v on free cells, summed over 2 × 2 children into the coarse right-hand side
/// (coarse fixed cells get 0); when norms is given, Σ r² per channel and per coarse row goes
/// into norms[row * C + c].
template <int C>
void residualRestrict(const Grid& g, float* rc, std::ptrdiff_t rcs, const std::uint8_t* fixedC, int wc, int hc,
                      double* norms) {
    forRows(hc, std::size_t(4) * wc, [&](int j0, int j1) {
        for (int j = j0; j < j1; ++j) {
            float* out = rc + j * rcs;
            std::fill_n(out, std::size_t(wc) * C, 0.0f);
            double sq[C] = {};
            for (int y = 2 * j; y < std::min(2 * j + 2, g.h); ++y) {
                const std::uint8_t* fr = g.fixed + std::size_t(y) * g.w;
                const float* row = g.v + y * g.vs;
                const float* rr = g.rhs ? g.rhs + y * g.rs : nullptr;
                for (int x = 0; x < g.w; ++x) {
                    if (fr[x]) continue;
                    float acc[C];
                    for (int c = 0; c < C; ++c) acc[c] = rr ? rr[x * C + c] : 0.0f;
                    int n = 0;
                    neighbourSum<C>(g, x, y, acc, n);
                    const float diag = float(n) + g.eps;
                    for (int c = 0; c < C; ++c) {
                        const float r = acc[c] - diag * row[x * C + c];
                        out[(x / 2) * C + c] += r;
                        sq[c] += double(r) * r;
                    }
                }
            }
            const std::uint8_t* fc = fixedC + std::size_t(j) * wc;
            for (int i = 0; i < wc; ++i)
                if (fc[i])
                    for (int c = 0; c < C; ++c) out[i * C + c] = 0.0f;
            if (norms)
                for (int c = 0; c < C; ++c) norms[j * C + c] = sq[c];
        }
    });
}

/// v += bilinear (cell-centred) interpolation of the coarse correction, on free cells.
template <int C>
void prolongAdd(const float* ec, std::ptrdiff_t ecs, int wc, int hc, const Grid& g) {
    forRows(g.h, g.w, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y) {
            const int cy0 = y / 2;
            const int cy1 = (y & 1) ? std::min(cy0 + 1, hc - 1) : std::max(cy0 - 1, 0);
            const float* r0 = ec + cy0 * ecs;
            const float* r1 = ec + cy1 * ecs;
            const std::uint8_t* fr = g.fixed + std::size_t(y) * g.w;
            float* row = g.v + y * g.vs;
            for (int x = 0; x < g.w; ++x) {
                if (fr[x]) continue;
                const int cx0 = x / 2;
                const int cx1 = (x & 1) ? std::min(cx0 + 1, wc - 1) : std::max(cx0 - 1, 0);
                for (int c = 0; c < C; ++c)
                    row[x * C + c] += 0.5625f * r0[cx0 * C + c] + 0.1875f * (r0[cx1 * C + c] + r1[cx0 * C + c]) +
                                      0.0625f * r1[cx1 * C + c];
            }
        }
    });
}

/// Floats of a coarse grid, in the calling thread's level workspace.
struct Floats {
    float* p = nullptr;
    std::size_t n = 0;
    float* data() const { return p; }
    float* begin() const { return p; }
    float* end() const { return p + n; }
};

struct CoarseGrid {
    int w = 0, h = 0;
    std::vector<std::uint8_t> fixed;
    Floats e, rhs;  // e is zeroed before each use and rhs written whole by the restriction
};

/// The coarse levels' floats are taken from a per-thread workspace: a solve allocating them fresh
/// spent more time in page faults than in the cycles (the studio solves on every frame while a
/// scribble moves). Kept up to 64 MB; a VCycle in use holds it (solves do not nest on a thread).
std::vector<float>& levelWorkspace() {
    thread_local std::vector<float> ws;
    return ws;
}

template <int C>
class VCycle {
public:
    VCycle(const Field& f, float eps) : m_f(f), m_eps(eps) {
        int w = f.width, h = f.height;
        const std::uint8_t* fine = f.fixed;
        int fw = w;
        while (w > 2 || h > 2) {
            const int cw = (w + 1) / 2, ch = (h + 1) / 2;
            CoarseGrid g;
            g.w = cw;
            g.h = ch;
            g.fixed.assign(std::size_t(cw) * ch, 0);
            for (int y = 0; y < h; ++y)
                for (int x = 0; x < w; ++x)
                    if (fine[std::size_t(y) * fw + x]) g.fixed[std::size_t(y / 2) * cw + x / 2] = 1;
            g.e.n = g.rhs.n = std::size_t(cw) * ch * C;
            m_levels.push_back(std::move(g));
            fine = m_levels.back().fixed.data();
            fw = cw;
            w = cw;
            h = ch;
        }
        if (!m_levels.empty()) m_norms.assign(std::size_t(m_levels[0].h) * C, 0.0);
        std::size_t total = 0;
        for (const CoarseGrid& g : m_levels) total += g.e.n + g.rhs.n;
        std::vector<float>& ws = levelWorkspace();
        if (ws.size() < total) ws.resize(total);
        float* next = ws.data();
        for (CoarseGrid& g : m_levels) {
            g.e.p = next;
            g.rhs.p = next + g.e.n;
            next += g.e.n + g.rhs.n;
        }
    }
    ~VCycle() {
        std::vector<float>& ws = levelWorkspace();
        if (ws.size() * sizeof(float) > (std::size_t(64) << 20)) std::vector<float>().swap(ws);
    }
    VCycle(const VCycle&) = delete;
    VCycle& operator=(const VCycle&) = delete;

    Grid finest() const {
        Grid g;
        g.v = m_f.data;
        g.vs = m_f.stride;
        g.fixed = m_f.fixed;
        g.w = m_f.width;
        g.h = m_f.height;
        g.eps = m_eps;
        return g;
    }
    Grid coarse(std::size_t l) {
        CoarseGrid& c = m_levels[l];
        Grid g;
        g.v = c.e.data();
        g.vs = std::ptrdiff_t(c.w) * C;
        g.rhs = c.rhs.data();
        g.rs = g.vs;
        g.fixed = c.fixed.data();
        g.w = c.w;
        g.h = c.h;
        g.eps = m_eps * float(std::pow(4.0, double(l + 1)));
        return g;
    }

    /// The worst channel's ‖r‖² ratio numerator, per channel, from the last restriction.
    void channelNorms(double* out) const {
        for (int c = 0; c < C; ++c) out[c] = 0.0;
        for (std::size_t j = 0; j < m_norms.size() / C; ++j)
            for (int c = 0; c < C; ++c) out[c] += m_norms[j * C + c];
    }

    /// Pre-smooth the finest grid and restrict its residual (whose norms are then available).
    void down(const CycleSettings& s) {
        const Grid g = finest();
        smooth<C>(g, s.preSmooth);
        if (m_levels.empty()) return;
        CoarseGrid& c = m_levels[0];
        residualRestrict<C>(g, c.rhs.data(), std::ptrdiff_t(c.w) * C, c.fixed.data(), c.w, c.h, m_norms.data());
    }
    /// Solve the coarse problems and correct and post-smooth the finest grid.
    void up(const CycleSettings& s) {
        const Grid g = finest();
        if (!m_levels.empty()) {
            solveCoarse(0, s);
            CoarseGrid& c = m_levels[0];
            prolongAdd<C>(c.e.data(), std::ptrdiff_t(c.w) * C, c.w, c.h, g);
        }
        smooth<C>(g, s.postSmooth);
    }
    bool hasCoarse() const { return !m_levels.empty(); }

    /// One V-cycle from zero for A z = r on the finest grid's free cells (z 0 on fixed cells),
    /// with the smoothing of each level's way up in the adjoint order of its way down: the
    /// preconditioner of pcg(). z and r are width × height × C, rows width·C floats apart.
    void precondition(float* z, const float* r, const CycleSettings& s) {
        Grid g = finest();
        g.v = z;
        g.vs = std::ptrdiff_t(g.w) * C;
        g.rhs = r;
        g.rs = g.vs;
        std::fill_n(z, std::size_t(g.w) * g.h * C, 0.0f);
        smooth<C>(g, s.preSmooth);
        if (!m_levels.empty()) {
            CoarseGrid& c = m_levels[0];
            residualRestrict<C>(g, c.rhs.data(), std::ptrdiff_t(c.w) * C, c.fixed.data(), c.w, c.h, nullptr);
            solveCoarse(0, s, true);
            prolongAdd<C>(c.e.data(), std::ptrdiff_t(c.w) * C, c.w, c.h, g);
        }
        smooth<C>(g, s.postSmooth, true);
    }

private:
    void solveCoarse(std::size_t l, const CycleSettings& s, bool symmetric = false) {
        CoarseGrid& c = m_levels[l];
        std::fill(c.e.begin(), c.e.end(), 0.0f);
        const Grid g = coarse(l);
        if (l + 1 == m_levels.size()) {
            if (symmetric) {
                smooth<C>(g, 16);
                smooth<C>(g, 16, true);
            } else {
                smooth<C>(g, 32);
            }
            return;
        }
        smooth<C>(g, s.preSmooth);
        CoarseGrid& n = m_levels[l + 1];
        residualRestrict<C>(g, n.rhs.data(), std::ptrdiff_t(n.w) * C, n.fixed.data(), n.w, n.h, nullptr);
        solveCoarse(l + 1, s, symmetric);
        prolongAdd<C>(n.e.data(), std::ptrdiff_t(n.w) * C, n.w, n.h, g);
        smooth<C>(g, s.postSmooth, symmetric);
    }

    Field m_f;
    float m_eps;
    std::vector<CoarseGrid> m_levels;
    std::vector<double> m_norms;
};

/// Σ r² per channel of rhs − A u over free cells; with zeroFree, free cells read as 0.
template <int C>
void residualNorms(const Field& f, float eps, bool zeroFree, double* out) {
    std::vector<double> rows(std::size_t(f.height) * C, 0.0);
    forRows(f.height, f.width, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y) {
            double sq[C] = {};
            const std::uint8_t* fr = f.fixed + std::size_t(y) * f.width;
            for (int x = 0; x < f.width; ++x) {
                if (fr[x]) continue;
                float acc[C] = {};
                int n = 0;
                auto add = [&](int qx, int qy) {
                    ++n;
                    const bool qFixed = f.fixed[std::size_t(qy) * f.width + qx] != 0;
                    if (zeroFree && !qFixed) return;
                    for (int c = 0; c < C; ++c) acc[c] += f.data[qy * f.stride + qx * C + c];
                };
                if (x > 0) add(x - 1, y);
                if (x < f.width - 1) add(x + 1, y);
                if (y > 0) add(x, y - 1);
                if (y < f.height - 1) add(x, y + 1);
                const float diag = float(n) + eps;
                for (int c = 0; c < C; ++c) {
                    const float self = zeroFree ? 0.0f : f.data[y * f.stride + x * C + c];
                    const float r = acc[c] - diag * self;
                    sq[c] += double(r) * r;
                }
            }
            for (int c = 0; c < C; ++c) rows[std::size_t(y) * C + c] = sq[c];
        }
    });
    for (int c = 0; c < C; ++c) out[c] = 0.0;
    for (int y = 0; y < f.height; ++y)
        for (int c = 0; c < C; ++c) out[c] += rows[std::size_t(y) * C + c];
}

template <int C>
double relative(const double* num, const double* den) {
    double worst = 0.0;
    for (int c = 0; c < C; ++c)
        if (den[c] > 0.0) worst = std::max(worst, std::sqrt(num[c] / den[c]));
    return worst;
}

template <int C>
CycleResult cycles(const Field& f, const CycleSettings& s, Progress& progress) {
    CycleResult result;
    double den[C], num[C];
    residualNorms<C>(f, s.epsilon, true, den);
    bool anything = false;
    for (int c = 0; c < C; ++c) anything = anything || den[c] > 0.0;
    if (!anything) {
        // Every constraint is 0 (or there is none): the solution is 0 on the free cells.
        for (int y = 0; y < f.height; ++y)
            for (int x = 0; x < f.width; ++x)
                if (!f.fixed[std::size_t(y) * f.width + x])
                    for (int c = 0; c < C; ++c) f.data[y * f.stride + x * C + c] = 0.0f;
        return result;
    }
    VCycle<C> vc(f, s.epsilon);
    while (result.cycles < s.maxCycles) {
        vc.down(s);
        if (vc.hasCoarse()) {
            vc.channelNorms(num);
            result.relativeResidual = relative<C>(num, den);
            // The residual is measured after the pre-smoothing: stop before correcting once it is small.
            if (result.relativeResidual < s.tolerance) break;
        }
        vc.up(s);
        ++result.cycles;
        if (!progress.step("multigrid", result.cycles, s.maxCycles)) {
            result.cancelled = true;
            return result;
        }
    }
    residualNorms<C>(f, s.epsilon, false, num);
    result.relativeResidual = relative<C>(num, den);
    return result;
}


/// The conjugate gradients' vectors, one workspace per thread for every channel count.
std::vector<float>& cgWorkspace() {
    thread_local std::vector<float> ws;
    return ws;
}

/// Per-row partial sums of a row function, added up in row order (so the result does not depend
/// on the threads' split): body(y, sums) adds into sums[0 .. K·C).
template <int C, int K, class Body>
void rowSums(int h, int w, double* out, Body&& body) {
    std::vector<double> rows(std::size_t(h) * K * C, 0.0);
    forRows(h, w, [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y) body(y, rows.data() + std::size_t(y) * K * C);
    });
    for (int i = 0; i < K * C; ++i) out[i] = 0.0;
    for (int y = 0; y < h; ++y)
        for (int i = 0; i < K * C; ++i) out[i] += rows[std::size_t(y) * K * C + i];
}

/// r = rhs − A u on free cells (the fixed neighbours' values are the right-hand side), 0 on
/// fixed cells; returns Σ r² per channel in sq[0 .. C) and Σ r(u_free = 0)² (the right-hand
/// side's) in sq[C .. 2C).
template <int C>
void residualOf(const Field& f, float eps, float* r, double* sq) {
    const int w = f.width;
    rowSums<C, 2>(f.height, w, sq, [&](int y, double* acc) {
        const std::uint8_t* fr = f.fixed + std::size_t(y) * w;
        const float* row = f.data + y * f.stride;
        float* out = r + std::size_t(y) * w * C;
        for (int x = 0; x < w; ++x) {
            if (fr[x]) {
                for (int c = 0; c < C; ++c) out[x * C + c] = 0.0f;
                continue;
            }
            float sum[C] = {}, rhs[C] = {};
            int n = 0;
            auto add = [&](const float* q, bool qFixed) {
                ++n;
                for (int c = 0; c < C; ++c) sum[c] += q[c];
                if (qFixed)
                    for (int c = 0; c < C; ++c) rhs[c] += q[c];
            };
            if (x > 0) add(row + (x - 1) * C, fr[x - 1] != 0);
            if (x < w - 1) add(row + (x + 1) * C, fr[x + 1] != 0);
            if (y > 0) add(row + x * C - f.stride, fr[x - std::ptrdiff_t(w)] != 0);
            if (y < f.height - 1) add(row + x * C + f.stride, fr[x + w] != 0);
            const float diag = float(n) + eps;
            for (int c = 0; c < C; ++c) {
                out[x * C + c] = sum[c] - diag * row[x * C + c];
                acc[c] += double(out[x * C + c]) * out[x * C + c];
                acc[C + c] += double(rhs[c]) * rhs[c];
            }
        }
    });
}

/// q = A p on free cells, p being 0 on fixed cells (so only free neighbours count); returns
/// p·q per channel.
template <int C>
void applyOperator(const float* p, float* q, const std::uint8_t* fixed, int w, int h, float eps, double* pq) {
    const std::ptrdiff_t s = std::ptrdiff_t(w) * C;
    rowSums<C, 1>(h, w, pq, [&](int y, double* acc) {
        const std::uint8_t* fr = fixed + std::size_t(y) * w;
        const float* row = p + y * s;
        float* out = q + y * s;
        for (int x = 0; x < w; ++x) {
            if (fr[x]) {
                for (int c = 0; c < C; ++c) out[x * C + c] = 0.0f;
                continue;
            }
            float sum[C] = {};
            int n = 0;
            auto add = [&](const float* v) {
                ++n;
                for (int c = 0; c < C; ++c) sum[c] += v[c];
            };
            if (x > 0) add(row + (x - 1) * C);
            if (x < w - 1) add(row + (x + 1) * C);
            if (y > 0) add(row + x * C - s);
            if (y < h - 1) add(row + x * C + s);
            const float diag = float(n) + eps;
            for (int c = 0; c < C; ++c) {
                out[x * C + c] = diag * row[x * C + c] - sum[c];
                acc[c] += double(out[x * C + c]) * row[x * C + c];
            }
        }
    });
}

template <int C>
CycleResult pcgOf(const Field& f, const CycleSettings& s, Progress& progress) {
    CycleResult result;
    const int w = f.width, h = f.height;
    const std::size_t n = std::size_t(w) * h * C;
    // The four vectors come from the calling thread's workspace: fresh pages cost more than the
    // arithmetic here (page faults are most of a first call's time at 960 × 540), and the studio
    // solves again on every frame while a scribble moves. Kept up to kKeptWorkspace bytes.
    constexpr std::size_t kKeptWorkspace = std::size_t(64) << 20;
    std::vector<float>& workspace = cgWorkspace();
    struct Release {
        std::vector<float>& ws;
        ~Release() {
            if (ws.size() * sizeof(float) > kKeptWorkspace) std::vector<float>().swap(ws);
        }
    } release{workspace};
    if (workspace.size() < 4 * n) workspace.resize(4 * n);
    float* const r = workspace.data();
    float* const z = r + n;
    float* const p = z + n;
    float* const q = p + n;
    std::fill_n(q, n, 0.0f);
    double norms[2 * C], rr[C], den[C];
    residualOf<C>(f, s.epsilon, r, norms);
    bool anything = false;
    for (int c = 0; c < C; ++c) {
        rr[c] = norms[c];
        den[c] = norms[C + c];
        anything = anything || den[c] > 0.0;
    }
    if (!anything) {
        // Every constraint is 0 (or there is none): the solution is 0 on the free cells.
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x)
                if (!f.fixed[std::size_t(y) * w + x])
                    for (int c = 0; c < C; ++c) f.data[y * f.stride + x * C + c] = 0.0f;
        return result;
    }
    std::optional<VCycle<C>> vc(std::in_place, f, s.epsilon);
    double rzOld[C] = {}, alpha[C] = {};
    auto worst = [&](const double* num) {
        double m = 0.0;
        for (int c = 0; c < C; ++c)
            if (den[c] > 0.0) m = std::max(m, std::sqrt(num[c] / den[c]));
        return m;
    };
    result.relativeResidual = worst(rr);
    bool restart = true;  // the first step starts the directions (p = z)
    while (result.cycles < s.maxCycles) {
        if (result.relativeResidual < s.tolerance) {
            // The recurrence's residual drifts below the true one in float: check the true one.
            // Still above the tolerance (near 1e-6, where CG's float updates stall), the V-cycles,
            // which smooth u itself, finish: the slow smooth modes are gone by now.
            residualOf<C>(f, s.epsilon, r, norms);
            for (int c = 0; c < C; ++c) rr[c] = norms[c];
            result.relativeResidual = worst(rr);
            if (result.relativeResidual < s.tolerance) return result;
            vc.reset();  // its levels' workspace goes to the V-cycles' own hierarchy
            CycleSettings rest = s;
            rest.maxCycles = s.maxCycles - result.cycles;
            const CycleResult v = cycles<C>(f, rest, progress);
            result.cycles += v.cycles;
            result.relativeResidual = v.relativeResidual;
            result.cancelled = v.cancelled;
            return result;
        }
        vc->precondition(z, r, s);
        // r·z, and z·q of the previous step's q = A p: the flexible (Polak–Ribière) β =
        // z·(r − r_old) / (r_old·z_old) = −α z·q / (r_old·z_old), robust to the V-cycle's
        // restriction not being its prolongation's transpose.
        double sums[2 * C];
        rowSums<C, 2>(h, w, sums, [&](int y, double* acc) {
            const std::size_t o = std::size_t(y) * w * C;
            for (int x = 0; x < w * C; x += C)
                for (int c = 0; c < C; ++c) {
                    acc[c] += double(r[o + x + c]) * z[o + x + c];
                    acc[C + c] += double(z[o + x + c]) * q[o + x + c];
                }
        });
        float beta[C];
        for (int c = 0; c < C; ++c)
            beta[c] = restart || rzOld[c] == 0.0 ? 0.0f : float(std::max(0.0, -alpha[c] * sums[C + c] / rzOld[c]));
        const bool first = restart;  // p is not set yet (the workspace holds anything) or is dropped
        restart = false;
        forRows(h, std::size_t(w), [&](int y0, int y1) {
            for (std::size_t i = std::size_t(y0) * w * C; i < std::size_t(y1) * w * C; i += C)
                for (int c = 0; c < C; ++c) p[i + c] = first ? z[i + c] : z[i + c] + beta[c] * p[i + c];
        });
        double pq[C];
        applyOperator<C>(p, q, f.fixed, w, h, s.epsilon, pq);
        float a[C];
        for (int c = 0; c < C; ++c) {
            alpha[c] = pq[c] > 0.0 ? sums[c] / pq[c] : 0.0;
            a[c] = float(alpha[c]);
            rzOld[c] = sums[c];
        }
        rowSums<C, 1>(h, w, rr, [&](int y, double* acc) {
            float* u = f.data + y * f.stride;
            const std::size_t o = std::size_t(y) * w * C;
            for (int x = 0; x < w; ++x)
                for (int c = 0; c < C; ++c) {
                    u[x * C + c] += a[c] * p[o + x * C + c];  // p is 0 on fixed cells
                    float& ri = r[o + x * C + c];
                    ri -= a[c] * q[o + x * C + c];
                    acc[c] += double(ri) * ri;
                }
        });
        ++result.cycles;
        result.relativeResidual = worst(rr);
        if (!progress.step("multigrid", result.cycles, s.maxCycles)) {
            result.cancelled = true;
            return result;
        }
    }
    // Out of iterations: report the true residual.
    residualOf<C>(f, s.epsilon, r, norms);
    for (int c = 0; c < C; ++c) rr[c] = norms[c];
    result.relativeResidual = worst(rr);
    return result;
}

template <class Fn>
decltype(auto) byChannels(int channels, Fn&& fn) {
    switch (channels) {
        case 1: return fn(std::integral_constant<int, 1>{});
        case 2: return fn(std::integral_constant<int, 2>{});
        case 3: return fn(std::integral_constant<int, 3>{});
        default: return fn(std::integral_constant<int, 4>{});
    }
}

}  // namespace

bool shutterDiffusionPass(const Field& f, const PassSettings& s, Progress& progress) {
    if (f.width <= 0 || f.height <= 0) return true;
    return byChannels(f.channels, [&](auto c) { return pass<decltype(c)::value>(f, s, progress); });
}

CycleResult vcycles(const Field& f, const CycleSettings& s, Progress& progress) {
    if (f.width <= 0 || f.height <= 0) return {};
    return byChannels(f.channels, [&](auto c) { return cycles<decltype(c)::value>(f, s, progress); });
}

CycleResult pcg(const Field& f, const CycleSettings& s, Progress& progress) {
    if (f.width <= 0 || f.height <= 0) return {};
    return byChannels(f.channels, [&](auto c) { return pcgOf<decltype(c)::value>(f, s, progress); });
}

double relativeResidual(const Field& f, float epsilon) {
    if (f.width <= 0 || f.height <= 0) return 0.0;
    return byChannels(f.channels, [&](auto c) {
        constexpr int C = decltype(c)::value;
        double num[C], den[C];
        residualNorms<C>(f, epsilon, true, den);
        residualNorms<C>(f, epsilon, false, num);
        return relative<C>(num, den);
    });
}

namespace {
template <int C>
void plainJacobiOf(ImageView u, ImageView scratch, const std::uint8_t* fixed, int sweeps) {
    const std::ptrdiff_t su = std::ptrdiff_t(u.stride() / sizeof(float));
    const std::ptrdiff_t ss = std::ptrdiff_t(scratch.stride() / sizeof(float));
    for (int k = 0; k < sweeps; k += 2) {
        jacobiFine<C>(u.row<float>(0), su, scratch.row<float>(0), ss, fixed, u.width(), u.height());
        jacobiFine<C>(scratch.row<float>(0), ss, u.row<float>(0), su, fixed, u.width(), u.height());
    }
}
}  // namespace

void plainJacobi(ImageView u, ImageView scratch, const std::uint8_t* fixed, int sweeps) {
    switch (u.channels()) {
        case 1: plainJacobiOf<1>(u, scratch, fixed, sweeps); break;
        case 2: plainJacobiOf<2>(u, scratch, fixed, sweeps); break;
        case 3: plainJacobiOf<3>(u, scratch, fixed, sweeps); break;
        case 4: plainJacobiOf<4>(u, scratch, fixed, sweeps); break;
        default: break;
    }
}

}  // namespace tl::solvers::mg
