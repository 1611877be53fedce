#pragma once
// Per-object time maps (dissertation 5.3.2): for each output frame t, the input time the object's
// pixels come from. Keyframes t_k carry a shift δ_k and a speed ρ_k for the segment that follows:
//
//     τ(t) = t_k + δ_k + ρ_k (t − t_k)        for t_k ≤ t < t_{k+1}
//
// (the text writes δ_k + t ρ_k, which jumps whenever ρ changes; written from the key, a speed
// change keeps τ continuous unless δ changes too). τ may be discontinuous. Before the first key
// τ(t) = t (the object keeps its own timing); no keys: the identity.
//
// Freeze and loop are conveniences that write keys of the same representation:
//   freeze at t0 (from output frame a on, holding input time t0): key (a, t0 − a, 0);
//   loop input [l0, l1) from output frame a: keys every period (l1 − l0) with δ chosen so the
//     segment restarts at l0, speed 1.
// The sampled frame of a fractional τ is round(τ) ("nearest") or a flow interpolation between
// ⌊τ⌋ and ⌈τ⌉ ("interpolated", vision/interpolate.h); τ outside the clip is clamped to it.
#include <vector>

#include "core/document/fields.h"

namespace tl::retime {

struct TimeKey {
    double t = 0.0;      // output frame where the segment starts
    double shift = 0.0;  // δ_k (frames)
    double speed = 1.0;  // ρ_k (input frames per output frame; 0 freezes, negative plays backwards)
    bool operator==(const TimeKey&) const = default;
};

template <class V, FieldsOf<TimeKey> Self>
void visitFields(V& v, Self& k) {
    v.required("t", k.t, Range{-1e9, 1e9}, "Output frame where this segment starts");
    v.field("shift", k.shift, Range{-1e7, 1e7}, "Time shift delta (frames)");
    v.field("speed", k.speed, Range{-1000.0, 1000.0}, "Playback speed rho (1: normal, 0: frozen)");
}

/// τ(t) for keys sorted by t (see the header comment).
double evaluateTimeMap(const std::vector<TimeKey>& keys, double t);

/// Keys that hold input time `inputTime` from output frame `from` on.
std::vector<TimeKey> freezeKeys(double from, double inputTime);

/// Keys that loop input frames [loopStart, loopEnd) from output frame `from` until `until`
/// (exclusive): one key per period.
std::vector<TimeKey> loopKeys(double from, double loopStart, double loopEnd, double until);

/// The input frame "nearest" sampling reads for τ, clamped to [0, frameCount − 1].
int nearestFrame(double tau, int frameCount);

}  // namespace tl::retime
