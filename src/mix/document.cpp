#include "mix/document.h"

namespace tl::mix {

Expected<MixDocument> readMixDocument(const LoadedDocument& doc) {
    MixDocument d;
    if (Status s = readFields(doc.root, d, doc.at()); !s) return s.error();
    if (!d.weights.empty() && static_cast<int>(d.weights.size()) != d.window)
        return doc.at("/weights").error("has " + std::to_string(d.weights.size()) + " values; the window has " +
                                        std::to_string(d.window) + ".");
    if (d.normalize) {
        double sum = 0;
        for (float w : effectiveWeights(MixDocument{d.input, d.first, d.window, d.step, d.weights, false})) sum += w;
        if (sum == 0.0) return doc.at("/weights").error("sum to 0, so they cannot be normalized (set \"normalize\": false).");
    }
    return d;
}

std::vector<float> effectiveWeights(const MixDocument& d) {
    std::vector<float> w = d.weights.empty() ? std::vector<float>(d.window, 1.0f) : d.weights;
    if (d.normalize) {
        double sum = 0;
        for (float x : w) sum += x;
        if (sum != 0.0)
            for (float& x : w) x = static_cast<float>(x / sum);
    }
    return w;
}

int outputFrameCount(const MixDocument& d, int inputFrames) {
    int usable = inputFrames - d.first - d.window;
    return usable < 0 ? 0 : usable / d.step + 1;
}

}  // namespace tl::mix
