#pragma once
// Weighted sum of K images: out(x) = Σ_k w_k · in_k(x), per sample, summed in float in the order
// k = 0…K−1 (acc = w_0·x_0, then acc = acc + w_k·x_k; a Half output is acc rounded to nearest). The kernel under shutter rendering (a shutter function is the weights over a window
// of frames) and light-painting accumulation (a stroke is the weights over capture frames).
// Integer inputs are normalized to 0…1 first. Memory-bound: each input sample is read once and
// each output sample written once; a block of a row is summed in registers over up to 12 inputs
// at a time (more inputs carry their partial sums in a cache-resident row buffer), half inputs
// are converted with F16C when the processor has it, and large outputs bypass the cache. On a
// 2-core machine 9 RGBA-half 1080p frames sum at about the speed of memcpy (bench/).
//
// Deterministic: split by rows only, no FMA contraction, so the result is bit-identical whatever
// the thread count. twin: shaders/core/weighted_sum.comp (gpu/weighted_sum.h).
#include <span>

#include "core/image/image.h"

namespace tl {

/// inputs: K ≥ 1 views of one spec (any sample type); weights: K values; out: same size and
/// channels, Half or Float. Returns false (and writes nothing) when the shapes disagree. NaN and
/// Inf inputs propagate (0 · NaN is NaN).
bool weightedSum(std::span<const ConstImageView> inputs, std::span<const float> weights, ImageView out);

}  // namespace tl
