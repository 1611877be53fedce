#pragma once
// The mix document (mode "mix"): timelight's simplest render, a sliding weighted mix of a
// clip's frames — the box-shutter long exposure a camera would have made, and the pipeline test
// of the foundation (read → linearize → weighted sum → encode → write) before the four editor
// modes. Output frame i is
//
//   out_i = Σ_{k=0}^{window−1} w_k · in(first + i·step + k) / Σ_k w_k      (normalize: true)
//
// in linear light. The output has floor((N − first − window) / step) + 1 frames for an input
// of N frames; a still output renders output frame `still_frame`.
#include <optional>
#include <string>
#include <vector>

#include "core/document/document.h"

namespace tl::mix {

struct MixDocument {
    MediaRef input;
    int first = 0;                // first input frame used
    int window = 8;               // input frames summed into one output frame
    int step = 8;                 // input frames between consecutive output frames
    std::vector<float> weights;   // window values; empty = a box (all 1)
    bool normalize = true;        // divide by Σ w, so a static scene keeps its brightness
    int stillFrame = 0;           // the output frame a still output shows
    std::optional<double> fps;    // output rate; default input rate / step

    bool operator==(const MixDocument&) const = default;
};

template <class V, FieldsOf<MixDocument> Self>
void visitFields(V& v, Self& d) {
    v.required("input", d.input, "The clip: a movie, an image sequence pattern or a still");
    v.field("first", d.first, Range{0, 100000000}, "First input frame");
    v.field("window", d.window, Range{1, 100000}, "Frames per output frame");
    v.field("step", d.step, Range{1, 100000}, "Input frames between output frames");
    v.field("weights", d.weights, Range{-1000.f, 1000.f}, "Weight of each frame in the window");
    v.field("normalize", d.normalize, "Divide by the sum of the weights");
    v.field("still_frame", d.stillFrame, Range{0, 100000000}, "Output frame of a still output");
    v.field("fps", d.fps, Range{0.001, 1000.0}, "Output frame rate");
}

/// Read a mix document; checks the weights' count against the window.
Expected<MixDocument> readMixDocument(const LoadedDocument& doc);

/// The weights actually applied (box when empty, normalized when asked).
std::vector<float> effectiveWeights(const MixDocument& d);

/// Output frames for an input of `inputFrames` frames (0 when the window does not fit).
int outputFrameCount(const MixDocument& d, int inputFrames);

}  // namespace tl::mix
