#pragma once
// The studio's incremental preview of a light painting (ModeInfo::incrementalPreview). The
// capture, its relighter and the accumulated painting are kept between edits; an update adds the
// light of the strokes that are new and subtracts that of the strokes that are gone. An edited
// stroke changes only from its first light that differs, so a stroke growing under the brush
// costs its new lights' images only: the dissertation's interface (2.3.3) relies on this
// linearity of light to repaint in real time. The visible trails are a maximum, not a sum: they
// are drawn again from every stroke (cheap, a few pixels each). Changing the capture or the
// relighting settings rebuilds everything; the drawings are sampled again when they change;
// exposure, ambient and the flare only compose again.
//
// The result is `timelight render`'s still for the same document to float rounding (the sums
// run in another order); after many removals the painting is rebuilt so rounding cannot pile up,
// and taking the last new stroke away again (undo, Esc) gives back the exact painting before it.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/document/mode_registry.h"
#include "lightpaint/document.h"
#include "lightpaint/render.h"

namespace tl::lightpaint {

class LightpaintPreview final : public IncrementalPreview {
public:
    Expected<Image> update(const LoadedDocument& doc, const RenderOptions& options, Progress& progress) override;
    std::string lastUpdate() const override { return m_last; }

    /// Removed strokes after which the painting is summed again from scratch.
    static constexpr int kRebuildAfterRemovals = 256;

private:
    struct PaintedStroke {
        Stroke stroke;
        std::vector<LightSample> samples;
    };
    Status rebuild(const LoadedDocument& doc, const LightpaintDocument& d, const RenderOptions& options,
                   gpu::Context* context, Progress& progress);
    Status updateDrawings(const LoadedDocument& doc, const LightpaintDocument& d);
    Status updateStrokes(const LightpaintDocument& d, int& added, int& removed, int& changed);
    void redrawTrail();
    static bool sameStrokes(const std::vector<Stroke>& strokes, const std::vector<PaintedStroke>& painted);

    std::string m_baseKey;  // what the capture and relighter were made from
    gpu::Context* m_context = nullptr;
    std::shared_ptr<CaptureBundle> m_bundle;
    std::shared_ptr<const Relighter> m_relighter;
    std::unique_ptr<Painting> m_painting;
    std::vector<PaintedStroke> m_strokes;  // in the document's order
    std::vector<Drawing> m_drawings;
    std::vector<LightSample> m_drawingSamples;
    Image m_drawingTrail;  // the drawings' own visible image (sampleDrawing draws it)
    /// The painting before the last new stroke began: undoing it or Esc while drawing it gives
    /// these exact pixels back, not the sum minus the stroke.
    struct Snapshot {
        Painting painting;
        std::vector<PaintedStroke> strokes;
        std::vector<Drawing> drawings;
    };
    std::optional<Snapshot> m_before;
    int m_removals = 0;
    int m_lastLights = 0;  // lights the last update added
    std::string m_last;
};

}  // namespace tl::lightpaint
