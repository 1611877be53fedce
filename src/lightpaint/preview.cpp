#include "lightpaint/preview.h"

#include "gpu/select.h"

namespace tl::lightpaint {

Expected<Image> LightpaintPreview::update(const LoadedDocument& doc, const RenderOptions& options, Progress& progress) {
    auto parsed = readLightpaintDocument(doc);
    if (!parsed) return parsed.error();
    const LightpaintDocument& d = *parsed;
    if (d.animation)
        return doc.at("/animation").error("makes the painting a clip; the incremental preview paints stills.");
    auto choice = gpu::parseGpuChoice(options.gpu);
    if (!choice) return choice.error();
    auto context = gpu::acquire(*choice, !options.quiet);
    if (!context) return context.error();

    // The capture and relighter depend on these alone (and on where the project is: its cache).
    const nlohmann::json fields = writeLightpaintDocument(d);
    const std::string baseKey =
        nlohmann::json{{"project", doc.path}, {"capture", fields.value("capture", nlohmann::json())},
                       {"relight", fields.value("relight", nlohmann::json())}, {"gpu", options.gpu}}
            .dump();
    bool rebuilt = false;
    if (!m_painting || baseKey != m_baseKey || *context != m_context || m_removals >= kRebuildAfterRemovals) {
        if (Status s = rebuild(doc, d, options, *context, progress); !s) return s.error();
        m_baseKey = baseKey;
        rebuilt = true;
    }
    if (Status s = checkInsideFrame(doc, d, m_bundle->width(), m_bundle->height()); !s) return s.error();
    const bool drawingsChanged = d.drawings != m_drawings;
    if (drawingsChanged) m_before.reset();
    if (drawingsChanged)
        if (Status s = updateDrawings(doc, d); !s) {
            m_painting.reset();  // half updated: the next update starts again
            return s.error();
        }
    int added = 0, removed = 0, changed = 0;
    m_lastLights = 0;
    bool restored = false;
    if (m_before && !drawingsChanged && m_before->drawings == m_drawings && sameStrokes(d.strokes, m_before->strokes)) {
        // Back to the painting before the last new stroke (undo, Esc): its exact pixels.
        m_painting = std::make_unique<Painting>(m_before->painting.clone());
        m_strokes = m_before->strokes;
        m_before.reset();
        restored = true;
    } else {
        if (d.strokes.size() > m_strokes.size())  // a new stroke begins: keep the painting without it
            m_before = Snapshot{m_painting->clone(), m_strokes, m_drawings};
        if (Status s = updateStrokes(d, added, removed, changed); !s) {
            m_painting.reset();
            m_before.reset();
            return s.error();
        }
    }
    redrawTrail();
    if (!progress.step("lightpaint", 1, 1)) return Error::cancelled();

    if (rebuilt) m_last = "rebuilt: " + std::to_string(m_strokes.size()) + " strokes";
    else if (restored) m_last = "restored the painting before the last new stroke";
    else if (added == 0 && removed == 0 && changed == 0 && !drawingsChanged) m_last = "composed again";
    else if (added == 0 && removed == 0 && !drawingsChanged)
        m_last = std::to_string(changed) + (changed == 1 ? " stroke" : " strokes") + " changed in place, " +
                 std::to_string(m_lastLights) + " lights added";
    else
        m_last = std::to_string(added) + (added == 1 ? " stroke" : " strokes") + " added, " + std::to_string(removed) +
                 " removed" + (changed ? ", " + std::to_string(changed) + " changed in place" : "") +
                 (drawingsChanged ? ", drawings sampled again" : "");
    return m_painting->compose(d.exposure, d.ambient, d.starburst);
}

bool LightpaintPreview::sameStrokes(const std::vector<Stroke>& strokes, const std::vector<PaintedStroke>& painted) {
    if (strokes.size() != painted.size()) return false;
    for (std::size_t i = 0; i < strokes.size(); ++i)
        if (!(strokes[i] == painted[i].stroke)) return false;
    return true;
}

Status LightpaintPreview::rebuild(const LoadedDocument& doc, const LightpaintDocument& d, const RenderOptions& options,
                                  gpu::Context* context, Progress& progress) {
    m_painting.reset();
    m_before.reset();
    m_strokes.clear();
    m_drawings.clear();
    m_drawingSamples.clear();
    m_removals = 0;
    auto bundle = captureFor(doc, d, options.noPrepare, progress);
    if (!bundle) return bundle.error();
    auto relighter = Relighter::create(*bundle, d.relight);
    if (!relighter) return relighter.error();
    m_bundle = *bundle;
    m_relighter = *relighter;
    m_context = context;
    m_painting = std::make_unique<Painting>(m_relighter, context);
    m_drawingTrail = Image(m_bundle->width(), m_bundle->height(), 3, PixelType::Float);
    return {};
}

Status LightpaintPreview::updateDrawings(const LoadedDocument& doc, const LightpaintDocument& d) {
    if (!m_drawingSamples.empty()) {
        if (Status s = m_painting->remove(m_drawingSamples); !s) return s;
        ++m_removals;
    }
    m_drawingSamples.clear();
    m_drawings.clear();
    m_drawingTrail = Image(m_bundle->width(), m_bundle->height(), 3, PixelType::Float);
    std::vector<LightSample> all;
    for (std::size_t i = 0; i < d.drawings.size(); ++i) {
        auto v = drawingLights(doc, d, i, m_bundle->width(), m_bundle->height(), m_drawingTrail.view());
        if (!v) return v.error();
        all.insert(all.end(), v->begin(), v->end());
    }
    if (Status s = m_painting->add(all, false); !s) return s;
    m_drawingSamples = std::move(all);
    m_drawings = d.drawings;
    return {};
}

Status LightpaintPreview::updateStrokes(const LightpaintDocument& d, int& added, int& removed, int& changed) {
    // The sum does not depend on the order: match old strokes to equal new ones, whatever their
    // place, and change only what is left over on either side.
    std::vector<PaintedStroke> next(d.strokes.size());
    std::vector<bool> kept(d.strokes.size(), false);
    std::vector<PaintedStroke*> left;
    for (PaintedStroke& old : m_strokes) {
        std::size_t j = 0;
        while (j < d.strokes.size() && (kept[j] || !(d.strokes[j] == old.stroke))) ++j;
        if (j < d.strokes.size()) {
            kept[j] = true;
            next[j] = std::move(old);
        } else {
            left.push_back(&old);
        }
    }
    // A new stroke whose lights begin as a left-over old stroke's do (the stroke growing under the
    // brush, its end point moved, the stroke given its id) changes only from where they differ.
    std::vector<LightSample> gone, fresh;
    std::vector<bool> used(left.size(), false);
    for (std::size_t j = 0; j < d.strokes.size(); ++j) {
        if (kept[j]) continue;
        next[j] = {d.strokes[j], sampleStroke(d.strokes[j])};
        const std::vector<LightSample>& now = next[j].samples;
        std::size_t best = 0, bestOld = left.size();
        for (std::size_t i = 0; i < left.size(); ++i) {
            if (used[i]) continue;
            const std::vector<LightSample>& was = left[i]->samples;
            std::size_t k = 0;
            while (k < was.size() && k < now.size() && was[k] == now[k]) ++k;
            if (k > best) best = k, bestOld = i;
        }
        if (bestOld < left.size()) {
            used[bestOld] = true;
            const std::vector<LightSample>& was = left[bestOld]->samples;
            gone.insert(gone.end(), was.begin() + static_cast<std::ptrdiff_t>(best), was.end());
            fresh.insert(fresh.end(), now.begin() + static_cast<std::ptrdiff_t>(best), now.end());
            ++changed;
        } else {
            fresh.insert(fresh.end(), now.begin(), now.end());
            ++added;
        }
    }
    for (std::size_t i = 0; i < left.size(); ++i)
        if (!used[i]) {
            gone.insert(gone.end(), left[i]->samples.begin(), left[i]->samples.end());
            ++removed;
        }
    if (!gone.empty()) {
        if (Status s = m_painting->remove(gone); !s) return s;
        m_removals += std::max(1, removed);
    }
    m_strokes = std::move(next);
    if (m_strokes.empty() && m_drawingSamples.empty()) {
        // Nothing left: start from exact zeros rather than from what the subtractions left.
        m_painting = std::make_unique<Painting>(m_relighter, m_context);
        m_removals = 0;
        return {};
    }
    if (!fresh.empty())
        if (Status s = m_painting->add(fresh, false); !s) return s;
    m_lastLights = static_cast<int>(fresh.size());
    return {};
}

void LightpaintPreview::redrawTrail() {
    Image& trail = m_painting->trail();
    trail = m_drawingTrail.clone();
    for (const PaintedStroke& p : m_strokes) drawTrail(p.samples, trail.view());
}

}  // namespace tl::lightpaint
