#pragma once
// Propagated object masks in the project's cache (core/cache/disk_cache.h): one entry per object,
// kind "retime-masks-<id>", one 8-bit PNG per input frame of the object's range. The key holds
// everything the masks are made from: the clip's identity (path, size, modification time) and
// size, the object's selection (start/end frame, rectangle, scribbles, corrections, lassos) and
// the propagation settings; a cache made for another clip or other settings is never found, so it
// is rebuilt (`timelight retime segment`, or render) — never used.
//
// Corrections: strokes and lassos of a frame are applied to that frame's mask right after it is
// propagated; those with feed_back (the default) also replace the propagator's state, so the
// following frames start from the corrected mask (re-propagation from that frame on). The entry
// keeps the propagator's state after every frame ("state-NNNNNN.zst") and, in its manifest, the
// corrections it was made with: a new correction on frame k re-propagates from k alone.
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "core/cache/disk_cache.h"
#include "core/cache/frame_cache.h"
#include "core/document/document.h"
#include "retime/document.h"

namespace tl::retime {

/// The clip, read through the frame cache and linearized to float (what every retime step reads).
class RetimeClip {
public:
    static Expected<std::unique_ptr<RetimeClip>> open(const LoadedDocument& doc, const RetimeDocument& d);
    const SourceInfo& info() const { return m_source->info(); }
    const std::string& id() const { return m_source->id(); }
    FrameSource& source() { return *m_source; }
    ColorSpace colorSpace() const { return m_cs; }
    const std::string& path() const { return m_path; }
    /// Frame i (clamped to the clip), linear float, 3 or 4 channels as stored.
    Expected<FramePtr> frame(int i);

private:
    std::unique_ptr<FrameSource> m_source;
    ColorSpace m_cs;
    std::string m_path;
};

/// The cache kind of an object's masks (its id, encoded to one file name).
std::string maskKind(std::string_view objectId);
inline std::string maskKind(const RetimeObject& o) { return maskKind(o.id); }
CacheKey maskKey(const RetimeClip& clip, const RetimeDocument& d, const RetimeObject& o);

/// The last input frame of an object's masks.
int objectLastFrame(const RetimeObject& o, int frameCount);

/// Apply the corrections of input frame f (strokes and lassos; `feedBackOnly` selects those that
/// feed back, else those that do not) to a U8 mask. Returns whether any applied.
bool applyCorrections(const RetimeObject& o, int f, ImageView mask, bool feedBackOnly);

/// Masks of every object, by input frame: from the cache (propagated) or from external media.
class MaskSet {
public:
    /// Opens the masks; a missing entry is propagated (with progress) unless noPrepare, which
    /// makes it an error naming `timelight retime segment`.
    static Expected<MaskSet> open(const LoadedDocument& doc, const RetimeDocument& d, RetimeClip& clip, bool noPrepare,
                                  Progress& progress);
    /// The U8 mask of object index `o` (its owner's, for a duplicate) at input frame f; all zero
    /// outside the object's frames.
    Expected<FramePtr> mask(int o, int f);
    int width() const { return m_width; }
    int height() const { return m_height; }
    /// Identifies the masks of object `o` (cache entry and key, or external media) for caches.
    const std::string& identity(int o) const { return m_sources[o].cacheId; }

private:
    struct Source {
        std::filesystem::path entry;              // cache entry folder, or empty
        std::shared_ptr<FrameSource> external;    // external masks
        int first = 0, last = -1;
        std::string cacheId;
    };
    std::vector<Source> m_sources;  // per object (duplicates point at their owner's)
    int m_width = 0, m_height = 0;
    FramePtr m_empty;
};

/// Propagate the masks of every object that has no complete cache entry (or all, every frame
/// again, with force), writing them into the project's cache. Returns the number of objects
/// propagated.
Expected<int> segmentObjects(const LoadedDocument& doc, const RetimeDocument& d, RetimeClip& clip, bool force,
                             Progress& progress);

/// Called when the stored mask of input frame `frame` is written, as `maskFile` of the entry being
/// written (a page shows it before the entry is complete; the file's folder is renamed when the
/// entry is done, so a late read fails and the page takes the complete entry).
using FrameReady = std::function<void(const std::filesystem::path& maskFile, int frame)>;

/// What propagateObject may take from the object's older entry.
enum class Reuse {
    EarlierFrames,  // the frames before the first one whose corrections changed
    Nothing,        // propagate every frame again (`retime segment --force`)
};

/// Propagate one object's masks into `cacheFolder` (what segmentObjects does per object). With
/// Reuse::EarlierFrames, when the object's older entry differs only by corrections from frame k
/// on, frames before k are taken from it and the propagation resumes from its state after k − 1:
/// the same masks as propagating from the start, in the time of the frames from k on.
Status propagateObject(RetimeClip& clip, const RetimeDocument& d, const RetimeObject& o,
                       const std::filesystem::path& cacheFolder, Progress& progress,
                       Reuse reuse = Reuse::EarlierFrames, const FrameReady& ready = {});

}  // namespace tl::retime
