#pragma once
// The label image of the photo being edited, made incrementally, and the last one made.
//
// The studio renders a motion blur document after every scribble. Segmenting it from scratch
// each time would throw away GrabCut's colour models, so one process-wide LayeredSegmentation
// (segmentation.h) is kept: a document whose segmentation inputs (photo, rectangle, imported
// masks, settings) equal the last one's, with the last one's scribbles followed by new ones,
// gets only the new ones added to the session (a few incremental iterations). Any other change
// (a scribble moved or removed, another rectangle) starts it again, which for a process's first
// document (the command line) is segmentLayers itself.
//
// The last labels made or read from the cache are kept with their cache key and components,
// for the studio's selection overlay (tints, outlines, ids) and for the tools that find the
// object under the pointer; listeners hear when new ones are kept.
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>

#include "core/document/document.h"
#include "motionblur/segmentation.h"

namespace tl::motionblur {

/// segmentLayers(in) through the session. `inputsKey` identifies everything the segmentation
/// reads except the scribbles (the session is reused only under the same key). Thread-safe:
/// one call segments at a time. A cancelled update leaves the session at its last state.
Expected<Image> sessionLayers(const LayerInput& in, std::uint64_t inputsKey, Progress& progress);

/// Labels a render used, with their 8-connected components.
struct SelectionSnapshot {
    std::uint64_t key = 0;  // labelsCacheKey(...).value() of the document they were made for
    std::shared_ptr<const Image> labels;
    std::shared_ptr<const Components> components;
};

/// Keep `labels` as the last selection (their components are found here) and tell the listeners.
void keepSelection(std::uint64_t key, const Image& labels);
std::optional<SelectionSnapshot> lastSelection();
/// The component of the snapshot under pixel (x, y); −1 on the background or outside.
int componentUnder(const SelectionSnapshot& s, int x, int y);
int componentCount(const SelectionSnapshot& s);
const Component& componentInfo(const SelectionSnapshot& s, int c);

/// The document object owning each of the snapshot's components (componentOwners, not
/// strict: an object whose point is on none picks nothing); empty for a document that does not
/// read.
std::vector<int> snapshotOwners(const LoadedDocument& doc, const SelectionSnapshot& s);

/// Called (on the thread that kept the labels) after each keepSelection.
void addSelectionListener(std::function<void()> listener);

/// How the session has made labels so far: full segmentations, and scribbles added incrementally.
struct SessionCounts {
    int starts = 0;
    int scribblesAdded = 0;
};
SessionCounts sessionCounts();

/// Forget the session and the last selection (tests that time a fresh start).
void resetSelectionSession();

}  // namespace tl::motionblur
