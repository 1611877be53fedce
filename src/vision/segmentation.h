#pragma once
// Interactive foreground segmentation from a box and scribbles: GrabCut (Rother, Kolmogorov and
// Blake 2004), coarse to fine, the object extraction of the motion-blur chapter (3.3.1: "the
// user defines a rectangle containing the potential foreground object; additional scribbles
// can be provided to refine the mask") and retime's GrabCut corrections (5.3.1).
//
// Model. Each pixel z (sRGB-encoded colour, 0…255 per channel) is foreground or background.
// Two Gaussian mixtures (K full-covariance components each) model the colours of the two
// labels; the energy of a labelling α is
//     E(α) = Σ_p −log P(z_p | GMM_α(p)) + γ Σ_{p~q, α(p)≠α(q)} exp(−β |z_p − z_q|²) / dist(p, q)
// over the 8-neighbourhood, with β = 1 / (2 ⟨|z_p − z_q|²⟩) (the mean over the image's
// neighbour pairs) and γ = 50, OpenCV's and the paper's values. Outside the rectangle and under
// a scribble the label is fixed; everything else is free. Each iteration assigns every pixel to
// its most likely component, re-learns both mixtures from all labelled pixels and solves the
// min-cut (cv::detail::GCGraph) over the free pixels only: a fixed neighbour's smoothness term
// becomes a data term of the free pixel, so fixed pixels cost nothing in the graph.
//
// Coarse to fine. GrabCut's cost grows faster than the pixel count (plain cv::grabCut at 960x540
// takes about 7 s here against 0.4 s at half that size), so:
//   1. coarse: the image is reduced (area average) until its long side is at most
//      `workingSidePx`; the mixtures are initialized with k-means and iterated there, and the
//      graph holds only the free pixels (inside the rectangle, off the scribbles);
//   2. fine: the coarse mask is brought to full resolution, and only a band of ±`bandPx` around
//      its boundary is re-decided, at full resolution, by a graph cut with the coarse mixtures
//      (refinement BandGraphCut), or by thresholding a guided filter of the upsampled mask at
//      0.5 (GuidedFilter, He et al. 2010, OpenCV contrib ximgproc), or not at all (None:
//      bilinear upsampling thresholded at 0.5). Scribbles and the rectangle stay hard at full
//      resolution too.
//   3. soft alpha (optional): the final mask guided-filtered by the image (radius
//      `alphaRadiusPx`), inside the band only; outside it alpha is the mask.
//
// Incremental. InteractiveSegmentation keeps the mixtures and the coarse labelling; a new
// scribble fixes its pixels and re-runs `incrementalIterations` iterations from that state
// (no k-means, no reset of the free pixels), then the fine step. The one-shot segment()
// is the same session run once.
//
// Input colour. U8 and U16 images hold encoded values (sRGB or similar: used as they are);
// half and float images are linear light and are sRGB-encoded first (values clamped to 0…1),
// because GrabCut's colour distances are meant for perceptual values. 3 or 4 channels (alpha
// ignored). Coordinates are pixels, pixel (i, j) covering [i, i+1) × [j, j+1) (core/geometry).
#include <cstdint>
#include <memory>
#include <vector>

#include <glm/vec2.hpp>

#include "core/document/fields.h"
#include "core/error.h"
#include "core/geometry/raster.h"
#include "core/image/image.h"
#include "core/progress.h"

namespace tl::vision {

enum class SegmentationRefinement { None, GuidedFilter, BandGraphCut };

struct SegmentationParams {
    int workingSidePx = 480;          // long side of the coarse level; smaller images run at full size
    int components = 5;               // Gaussians per colour model (GrabCut's K)
    int iterations = 5;               // coarse iterations from scratch (at most)
    int incrementalIterations = 3;    // coarse iterations after a new scribble (at most)
    float convergence = 0.001f;       // stop iterating when this fraction of free pixels changed
    float smoothness = 50.0f;         // γ
    SegmentationRefinement refinement = SegmentationRefinement::BandGraphCut;
    int bandPx = 8;                   // half-width of the full-resolution band (px)
    bool softAlpha = true;            // also make a guided-filter alpha matte
    int alphaRadiusPx = 4;            // guided-filter radius for the soft alpha (px)
    float alphaEpsilon = 1e-3f;       // guided-filter regularization (colour on a 0…1 scale)
    int seed = 1;                     // k-means seed: results are reproducible
    bool operator==(const SegmentationParams&) const = default;
};

template <class V, FieldsOf<SegmentationParams> Self>
void visitFields(V& v, Self& p) {
    v.field("working_side_px", p.workingSidePx, Range{64, 8192}, "Long side of the coarse GrabCut level (px)");
    v.field("components", p.components, Range{1, 10}, "Gaussians per colour model");
    v.field("iterations", p.iterations, Range{1, 20}, "Coarse iterations from scratch (at most)");
    v.field("incremental_iterations", p.incrementalIterations, Range{1, 20},
            "Coarse iterations after a new scribble (at most)");
    v.field("convergence", p.convergence, Range{0.f, 0.5f},
            "Stop when this fraction of the free pixels changed label");
    v.field("smoothness", p.smoothness, Range{0.f, 1000.f}, "Weight of the boundary term (gamma)");
    v.choice("refinement", p.refinement,
             {{"none", SegmentationRefinement::None},
              {"guided_filter", SegmentationRefinement::GuidedFilter},
              {"band_graph_cut", SegmentationRefinement::BandGraphCut}},
             "How the boundary is refined at full resolution");
    v.field("band_px", p.bandPx, Range{1, 64}, "Half-width of the full-resolution refinement band (px)");
    v.field("soft_alpha", p.softAlpha, "Also compute a soft alpha matte");
    v.field("alpha_radius_px", p.alphaRadiusPx, Range{1, 32}, "Guided-filter radius of the alpha matte (px)");
    v.field("alpha_epsilon", p.alphaEpsilon, Range{1e-6f, 1.f}, "Guided-filter regularization");
    v.field("seed", p.seed, Range{0, 1 << 30}, "k-means seed");
}

enum class ScribbleLabel : std::uint8_t { Foreground, Background };

/// A brush stroke that fixes the label of the pixels it covers by half or more.
struct Scribble {
    std::vector<glm::vec2> points;  // px
    float widthPx = 8.0f;
    ScribbleLabel label = ScribbleLabel::Foreground;
};

struct SegmentationInput {
    ConstImageView image;           // 3 or 4 channels; see the header comment for colour
    PixelRect rect;                 // the object lies inside; everything outside is background
    std::vector<Scribble> scribbles;
};

struct SegmentationStats {
    int coarseWidth = 0, coarseHeight = 0;
    int coarseIterations = 0;       // iterations run by the last call
    int coarseFreePixels = 0;       // graph nodes at the coarse level
    int bandFreePixels = 0;         // graph nodes (or filtered pixels) of the full-resolution band
};

struct SegmentationResult {
    Image mask;                     // U8, 1 channel, image size: 255 foreground, 0 background
    Image alpha;                    // Float, 1 channel, 0…1; empty unless params.softAlpha
    SegmentationStats stats;
};

/// A segmentation session on one image: start() segments from the rectangle and scribbles;
/// addScribble() refines from the session's models instead of starting over. Owns a copy of
/// what it needs (the view passed in may go away). Move-only.
class InteractiveSegmentation {
public:
    /// Validates the input (an Error names the problem: empty rectangle, rectangle outside the
    /// image, channel count, a degenerate scribble, nothing left for one of the labels) and runs
    /// the full segmentation. A rectangle partly outside the image is clipped to it. Progress
    /// stage "segmentation"; Error::cancelled() when it asks to stop.
    static Expected<InteractiveSegmentation> start(const SegmentationInput& input, const SegmentationParams& params,
                                                   Progress& progress);

    /// Adds a scribble and re-runs incrementally. A scribble with fewer than two points or
    /// a non-positive width is an error; a refused or cancelled scribble leaves the session as
    /// it was.
    Expected<SegmentationResult> addScribble(const Scribble& scribble, Progress& progress);

    /// The latest result.
    const SegmentationResult& result() const;

    InteractiveSegmentation(InteractiveSegmentation&&) noexcept;
    InteractiveSegmentation& operator=(InteractiveSegmentation&&) noexcept;
    ~InteractiveSegmentation();

    struct State;

private:
    explicit InteractiveSegmentation(std::unique_ptr<State> s);
    std::unique_ptr<State> m_state;
};

/// One-shot segmentation: InteractiveSegmentation::start(...).result().
Expected<SegmentationResult> segment(const SegmentationInput& input, const SegmentationParams& params,
                                     Progress& progress);

}  // namespace tl::vision
