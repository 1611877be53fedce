#pragma once
// The shutter preset library (resources/shutters/*.json), listed by the editor and named by a
// shutter's "preset" field. A preset is a generator with parameters, so it fits any window:
//
//   {"name": "cinema-180", "label": "180° cinema shutter", "description": "...",
//    "generator": "angle", "params": {"degrees": 180}}
//
// Generators (window W = Τ+1):
//   delta   {"offset": k | "first" | "middle" | "last"}      one frame
//   box     {"frames": N} or {"fraction": f}                the first N (or ⌈f·W⌉) frames
//   angle   {"degrees": θ}                                 a cinema shutter: the first θ/360 of the window
//   ramp    {"direction": "open" | "close"}                slow open (0 → 1) or slow close (1 → 0)
//   triangle {}                                            0 → 1 → 0
//   stutter {"period": P}                                  a delta every P frames
//   echo    {"period": P, "decay": d}                      deltas every P frames, weights 1, d, d², …
//   strobe  {"period": P, "open": O}                       O open frames out of every P
// A set-up preset ("generator": "setup") instead holds a whole shutter configuration — the
// document's "default_shutter" and "shutters", with their annotations — whose points and position
// offsets are fractions [u, v] of the frame (x = u·w, y = v·h; widths stay in pixels): the
// two-shutter rolling shutter (the top row sees the first frame of the window, the bottom row the
// last). It is not one shutter's weights: a shutter whose "preset" names it is refused. Applying
// it replaces a document's default and shutters for a frame size (applySetup; the command line's
// `timelight shutter setup`).
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "temporal/shutter_function.h"

namespace tl::shutter {

struct Preset {
    std::string name, label, description, generator;
    nlohmann::json params = nlohmann::json::object();
    nlohmann::json setup;  // generator "setup" only
};

/// The presets' folder: $TL_RESOURCE_DIR/shutters, an installed tree's resources/shutters, or the build's.
std::string presetFolder();

/// Every preset in the folder, sorted by name; an error names a malformed file.
Expected<std::vector<Preset>> listPresets(const std::string& folder = presetFolder());
Expected<Preset> findPreset(const std::string& name, const std::string& folder = presetFolder());

/// The weights a generator gives for a window (errors: unknown generator, bad parameters).
Expected<temporal::ShutterFunction> generateShutter(const Preset& p, int window);

/// A set-up preset as the document fields "default_shutter" and "shutters" for a width × height
/// frame and window: points and offsets in pixels, each shutter's "preset" resolved into its
/// weights for the window. Errors name the preset and the bad field (a preset that is not a
/// set-up, a point that is not [u, v], annotations on the default shutter, a nested set-up).
Expected<nlohmann::json> presetSetup(const Preset& p, int width, int height, int window);

/// Replace fields' "default_shutter" and "shutters" by the set-up's for a width × height frame
/// and the fields' "window" (16 when absent); the other fields stay as they are.
Status applySetup(nlohmann::json& fields, const Preset& p, int width, int height);

}  // namespace tl::shutter
