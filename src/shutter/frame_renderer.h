#pragma once
// The state a shutter render keeps from one output frame to the next: the prepared clip, the
// coefficient map (diffused only when the active shapes change), the shutter set and its LUT,
// the per-pixel weights of static annotations, the running box sum. renderShutter draws every
// output frame through one; the studio keeps one across playback and edits, so its frame is the
// render's frame (an edit rebuilds only what it touched: a bar dragged rebuilds the set, a
// scribble the coefficients).
#include <memory>
#include <string>

#include "core/document/mode_registry.h"
#include "core/image/image.h"
#include "core/io/frame_source.h"
#include "shutter/coefficients.h"
#include "shutter/document.h"
#include "shutter/full_exposure.h"
#include "temporal/gpu_temporal_sum.h"
#include "temporal/lut.h"
#include "temporal/temporal_sum.h"

namespace tl::shutter {

class ShutterFrameRenderer {
public:
    ShutterFrameRenderer();
    ~ShutterFrameRenderer();

    /// Read the document and open (or keep) its prepared clip; preparation (full exposure) runs
    /// here with `progress`. Keeps every cache the new document leaves valid.
    Status setDocument(const LoadedDocument& doc, const RenderOptions& options, Progress& progress);

    const ShutterDocument& document() const { return m_doc; }
    const PreparedClip& prepared() const { return m_prepared; }
    const SourceInfo& info() const { return m_source->info(); }
    /// Output frames of the prepared clip (windows that fit).
    int outputFrames() const { return m_outputFrames; }

    /// Output frame i into `out` (the clip's size and channels, Float).
    Status render(int i, Image& out);

    /// What the last render did, for the studio's label and tests ("sum", "coefficients",
    /// "set", "box").
    const std::string& lastUpdate() const { return m_last; }
    int solves() const { return m_coefficients.solves(); }

private:
    Status renderUniform(const temporal::ShutterFunction& s, int t, Image& out);

    ShutterDocument m_doc;
    PreparedClip m_prepared;
    std::unique_ptr<FrameSource> m_source;
    int m_outputFrames = 0;
    std::string m_gpu;
    std::unique_ptr<temporal::GpuTemporalSum> m_gpuSum;
    CoefficientCache m_coefficients;
    std::vector<temporal::ShutterFunction> m_current;
    temporal::InterpolationParams m_ip;
    std::unique_ptr<temporal::ShutterSet> m_set;
    std::unique_ptr<temporal::ShutterLut> m_lut;
    std::unique_ptr<temporal::BoxRunningSum> m_box;
    std::unique_ptr<temporal::PixelWeights> m_weights;
    InterpolationSettings m_setSettings;
    int m_lastSolve = -1, m_lastSetVersion = -1, m_setVersion = 0;
    std::string m_last;
};

}  // namespace tl::shutter
