#pragma once
// Full-exposure preparation (dissertation appendix B.1): the mode assumes a clip whose shutter
// never closes. For an ordinary clip shot at shutter angle θ, each frame records θ/360 of its
// frame interval; k in-between frames per interval (synthesized by vision::interpolateFrames from
// bidirectional optical flow) make (k + 1) samples per interval, each standing for 1/(k + 1) of
// it. k = ⌈360/θ⌉ − 1 by default (180° → 1, 45° → 7, 360° → 0), or the user's `in_between`.
// A source at 180° or more already holds motion blur of at least half an interval, which the
// in-between frames cannot remove (the appendix's caveat: their exposures overlap): warn.
//
// The result is an EXR (half) sequence in the project's cache folder (core/cache/disk_cache.h,
// kind "shutter-full-exposure"), keyed by the media's identity, k and the interpolation and flow
// settings: made once, complete or absent, reused by every later render.
#include <optional>
#include <string>

#include "core/document/document.h"
#include "core/progress.h"
#include "shutter/document.h"

namespace tl::shutter {

/// k for a source angle (degrees), or the explicit count.
int inBetweenFrames(const FullExposure& f);

/// The warning for a source angle, empty below 180°.
std::string fullExposureWarning(const FullExposure& f);

struct PreparedClip {
    std::string path;   // the media to render from (the input itself when fully exposed)
    ColorSpace colorSpace;
    double fps = 0.0;   // of the prepared clip (source rate × (k + 1)); 0 when unknown
    int factor = 1;     // k + 1
    bool cached = false;  // the preparation was found in the cache
};

/// The clip the render reads: the input itself when fully exposed, else the cached (or newly
/// made, with progress "full exposure") in-between sequence. noPrepare: a missing preparation
/// is an error instead of being made.
Expected<PreparedClip> prepareFullExposure(const LoadedDocument& doc, const ShutterDocument& d, bool noPrepare,
                                           bool quiet, Progress& progress);

}  // namespace tl::shutter
