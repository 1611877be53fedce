#include "motionblur/selection_session.h"

#include <mutex>

#include "motionblur/render.h"
#include <vector>

namespace tl::motionblur {

namespace {

bool sameScribble(const LayerScribble& a, const LayerScribble& b) {
    return a.label == b.label && a.widthPx == b.widthPx && a.points == b.points;
}

struct Session {
    std::mutex segmenting;  // held through a whole update
    std::optional<LayeredSegmentation> layers;
    std::uint64_t inputsKey = 0;
    std::vector<LayerScribble> scribbles;  // what the session holds
    SessionCounts counts;

    std::mutex kept;  // guards the snapshot and the listeners
    std::optional<SelectionSnapshot> last;
    std::vector<std::function<void()>> listeners;
};

Session& session() {
    static Session s;
    return s;
}

/// The session holds a prefix of `wanted` (the same scribbles, in order, then maybe more).
bool extends(const std::vector<LayerScribble>& held, const std::vector<LayerScribble>& wanted) {
    if (held.size() > wanted.size()) return false;
    for (std::size_t i = 0; i < held.size(); ++i)
        if (!sameScribble(held[i], wanted[i])) return false;
    return true;
}

}  // namespace

Expected<Image> sessionLayers(const LayerInput& in, std::uint64_t inputsKey, Progress& progress) {
    Session& s = session();
    std::lock_guard lock(s.segmenting);
    if (s.layers && s.inputsKey == inputsKey && extends(s.scribbles, in.scribbles)) {
        for (std::size_t i = s.scribbles.size(); i < in.scribbles.size(); ++i) {
            if (Status st = s.layers->addScribble(in.scribbles[i], progress); !st) {
                // Layer 1 refused it or it was cancelled: the session is as before. A deeper
                // layer that failed kept it (segmentation.h): start again next time.
                if (st.error().kind != ErrorKind::Cancelled) s.layers.reset();
                return st.error();
            }
            s.scribbles.push_back(in.scribbles[i]);
            ++s.counts.scribblesAdded;
        }
        return s.layers->labels().clone();
    }
    s.layers.reset();
    auto started = LayeredSegmentation::start(in, progress);
    if (!started) return started.error();
    s.layers.emplace(std::move(*started));
    ++s.counts.starts;
    s.inputsKey = inputsKey;
    s.scribbles = in.scribbles;
    return s.layers->labels().clone();
}

void keepSelection(std::uint64_t key, const Image& labels) {
    Session& s = session();
    SelectionSnapshot snap;
    snap.key = key;
    snap.labels = std::make_shared<const Image>(labels.clone());
    snap.components = std::make_shared<const Components>(layerComponents(snap.labels->view()));
    std::vector<std::function<void()>> listeners;
    {
        std::lock_guard lock(s.kept);
        s.last = std::move(snap);
        listeners = s.listeners;
    }
    for (const auto& f : listeners) f();
}

std::optional<SelectionSnapshot> lastSelection() {
    Session& s = session();
    std::lock_guard lock(s.kept);
    return s.last;
}

int componentUnder(const SelectionSnapshot& s, int x, int y) {
    if (!s.components || x < 0 || y < 0 || y >= s.components->ids.rows || x >= s.components->ids.cols) return -1;
    return s.components->ids.at<int>(y, x);
}

int componentCount(const SelectionSnapshot& s) { return s.components ? static_cast<int>(s.components->list.size()) : 0; }

const Component& componentInfo(const SelectionSnapshot& s, int c) { return s.components->list.at(static_cast<std::size_t>(c)); }

std::vector<int> snapshotOwners(const LoadedDocument& doc, const SelectionSnapshot& s) {
    if (!s.components) return {};
    auto d = readMotionBlurDocument(doc);
    if (!d) return {};
    auto owners = componentOwners(*d, *s.components, doc.at(), false);
    return owners ? *owners : std::vector<int>{};
}

void addSelectionListener(std::function<void()> listener) {
    Session& s = session();
    std::lock_guard lock(s.kept);
    s.listeners.push_back(std::move(listener));
}

SessionCounts sessionCounts() {
    Session& s = session();
    std::lock_guard lock(s.segmenting);
    return s.counts;
}

void resetSelectionSession() {
    Session& s = session();
    std::scoped_lock lock(s.segmenting, s.kept);
    s.layers.reset();
    s.scribbles.clear();
    s.last.reset();
}

}  // namespace tl::motionblur
