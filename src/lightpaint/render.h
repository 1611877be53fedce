#pragma once
// Rendering a light-painting document (document.h):
//
//   out = exposure · (ambient · A + Σ_i a_i(x) L_i + trail + flare)
//
// A the capture's ambient image per frame, a_i the coefficients every stroke sample and drawing
// light adds (relight/relighter.h), accumulated incrementally into one image (accumulate.h) on
// the CPU or, with a GPU context, by the GPU twin. A still output renders the strokes and
// drawings; with an animation, frame f adds the light moving along the animated stroke's path
// between progress(f) and progress(f + 1) — alone (short exposure) or on top of every earlier
// frame's (accumulating long exposure). The capture comes from the project's cache (prepared
// on demand with progress, or an error naming the command when RenderOptions::noPrepare), or
// from an exported bundle folder.
#include <memory>

#include "core/cache/disk_cache.h"
#include "core/document/mode_registry.h"
#include "lightpaint/accumulate.h"
#include "lightpaint/document.h"
#include "lightpaint/strokes.h"

namespace tl::lightpaint {

/// The kind of a capture preparation's entry in a project's cache folder.
constexpr const char* kCaptureCacheKind = "lightpaint-capture";

/// The cache key of a document's capture preparation: the videos' identities (resolved path —
/// symbolic links and ".." resolved —, size, modification time) and the preparation parameters.
/// Nothing of the project file: a copy of the project anywhere has the same key.
CacheKey captureCacheKey(const LoadedDocument& doc, const LightpaintDocument& d);

/// The capture a document paints with: its exported bundle, or the preparation of its videos in
/// its cache folder (documentCacheFolder: "NAME.cache/lightpaint-capture"), else the same
/// preparation adopted from another project's cache folder beside it (hard links), else
/// prepared now (unless noPrepare: an error naming the command).
Expected<std::shared_ptr<CaptureBundle>> captureFor(const LoadedDocument& doc, const LightpaintDocument& d,
                                                    bool noPrepare, Progress& progress);

/// An incremental painting: the accumulated lighting, the visible trail and the coefficients so
/// far. add() costs the new samples' images only.
class Painting {
public:
    explicit Painting(std::shared_ptr<const Relighter> relighter, gpu::Context* context = nullptr);
    Painting clone() const;
    /// Add point lights (a stroke's samples, a drawing's pixels); trail drawn when `drawTrail`.
    Status add(std::span<const LightSample> samples, bool withTrail = true);
    /// Take samples away again (a deleted or edited stroke): its images' contributions subtracted.
    Status remove(std::span<const LightSample> samples);
    /// Several strokes at once: one accumulation pass, each stroke's trail drawn on its own.
    Status add(const std::vector<std::vector<LightSample>>& strokes);
    /// The coefficients the samples would add (no accumulation).
    Coefficients coefficients(std::span<const LightSample> samples) const;
    const Image& lighting() const { return m_acc; }   // Σ a_i L_i
    Image& trail() { return m_trail; }
    const Coefficients& total() const { return m_total; }
    /// exposure · (ambient · A + lighting + trail + flare) as a new Float RGB image.
    Image compose(float exposure, float ambient, const Starburst& flare) const;

private:
    std::shared_ptr<const Relighter> m_relighter;
    gpu::Context* m_context;
    Image m_acc, m_trail;
    Coefficients m_total;
};

/// Frames outside the image are an error naming the point; checks every stroke and drawing.
Status checkInsideFrame(const LoadedDocument& doc, const LightpaintDocument& d, int width, int height);

/// The point lights of drawing i (its file sampled at the frame size), its image drawn into
/// `trail`; a missing file is an error on /drawings/i/path.
Expected<std::vector<LightSample>> drawingLights(const LoadedDocument& doc, const LightpaintDocument& d, std::size_t i,
                                                 int width, int height, ImageView trail);

Status renderLightpaint(const RenderJob& job, Progress& progress);

/// `timelight lightpaint prepare VIDEO... -o DIR [--ambient-frames N] [--color-space CS] [--quiet]`.
Status prepareCommand(const std::vector<std::string>& args, Progress& progress);

/// The demo: a synthetic capture (sample_capture.h) and two projects (a still painting and an
/// animation).
Expected<std::vector<DemoProject>> makeLightpaintDemo(const std::filesystem::path& folder, Progress& progress);

}  // namespace tl::lightpaint
