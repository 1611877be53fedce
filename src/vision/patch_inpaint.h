#pragma once
// Exemplar inpainting: a hole filled from patches of the same image, coarse to fine (Wexler,
// Shechtman and Irani, "Space-time completion of video", 2007, with Barnes et al.'s PatchMatch,
// 2009, for the nearest patches). What motion blur fills the background an object reveals with:
// texture and structure (mortar lines, floor boards) continue into the hole instead of being
// smeared or mirrored.
//
//   1. A pyramid: each level halves the image (the mean of the known pixels of a 2×2 block); a
//      coarse pixel is in the hole when any of its four is, a source when all four are. Levels are
//      added until the hole is at most a few pixels deep.
//   2. On the coarsest level the hole starts as the mean of its known border, spread inwards.
//   3. On each level, a few times: PatchMatch finds for every patch that touches the hole the
//      most similar patch (sum of squared differences over the whole patch) lying wholly on
//      source pixels, never in the hole; then every hole pixel becomes the weighted mean of what
//      the patches over it propose, each weighted by exp(−d / 2σ²), σ² the median distance —
//      the patches that fit best win, so edges stay sharp.
//   4. The nearest patches go up a level (coordinates doubled) and vote the finer level's start.
//   5. The seam: the patches also predict the known pixels around the hole; the difference
//      between those and the real ones is spread smoothly into the hole by the guided Poisson
//      solver (solvers/poisson.h, the fill as the guide), so no edge is left at the border.
//      The random search reaches the whole image on every level by default (refineRadiusPx
//      limits it below the coarsest: faster, but on bricks 2–3 dB worse in the hole).
// The search runs in parallel bands of rows with their own random streams: the fill is the same
// whatever the thread count.
//
// Pixels that are neither hole nor source (another object's) are left out of the distances: a
// patch over the hole's edge is matched on what it shows of the source and of the fill only.
// Only pixels of `hole` change. Deterministic: the random search uses a fixed seed.
#include <cstdint>

#include "core/error.h"
#include "core/image/image.h"
#include "core/progress.h"

namespace tl::vision {

struct PatchInpaintParams {
    int patchRadius = 3;          // patches of (2r + 1)² pixels
    int iterations = 5;           // search-and-vote rounds per level (the coarsest gets twice)
    int finestIterations = 2;     // on the full-size level, which starts from a good field
    int refineRadiusPx = 1 << 20; // the random search's reach below the coarsest level (px)
    bool blendSeams = true;       // a guided Poisson solve (solvers/poisson.h) takes the seam away
    int deepestCoarsePx = 3;      // levels are added until the hole is at most this deep
    std::uint32_t seed = 0x5eed;  // the random search's
};

/// Fill the pixels of `image` (Float, 1–4 channels) where `hole` (U8, > 127) is set from
/// patches lying wholly where `source` (U8, > 127) is set and `hole` is not. Errors: sizes that
/// differ, no source patch at all, cancellation.
Status patchInpaint(ImageView image, ConstImageView hole, ConstImageView source, const PatchInpaintParams& params,
                    Progress& progress);

}  // namespace tl::vision
