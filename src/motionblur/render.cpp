#include "motionblur/render.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>

#include "core/geometry/spline.h"
#include "core/document/schema.h"
#include "core/document/output_settings.h"
#include "core/io/frame_sink.h"
#include "core/io/image_io.h"
#include "gpu/select.h"
#include "motionblur/effects.h"
#include "motionblur/fields.h"
#include "motionblur/sample_photo.h"
#include "motionblur/selection_session.h"

namespace tl::motionblur {

namespace fs = std::filesystem;

namespace {

const ModeRegistrar kRegistrar(ModeInfo{"motionblur",
                                        "motion blur added to one photo: layered objects, occlusion-correct blur, "
                                        "direction fields, HDR, Harris shutter, trails",
                                        renderMotionBlur, makeMotionBlurDemo, {}, "/photo",
                                        [] { return fieldSchema(MotionBlurDocument{}); },
                                        [](const LoadedDocument&) { return true; },
                                        0.5});  // proxy: the labels at full size, the blur at half

PixelRect rectOf(const std::vector<float>& r) {
    return {static_cast<int>(std::floor(r[0])), static_cast<int>(std::floor(r[1])), static_cast<int>(std::ceil(r[2])),
            static_cast<int>(std::ceil(r[3]))};
}

Axis axisOf(const MirrorAxis& m) { return {toPoint(m.from), toPoint(m.to)}; }

Motion mirrored(const Motion& m, const Axis& axis) {
    Motion r = m;
    if (m.vector.size() == 2) {
        glm::vec2 v = reflectVector(toPoint(m.vector), axis);
        r.vector = {v.x, v.y};
    }
    auto reflectList = [&](std::vector<std::vector<float>>& list) {
        for (auto& p : list) {
            glm::vec2 q = reflectPoint({p[0], p[1]}, axis);
            p = {q.x, q.y};
        }
    };
    reflectList(r.path);
    for (FieldSegment& s : r.segments) {
        glm::vec2 a = reflectPoint(toPoint(s.from), axis), b = reflectPoint(toPoint(s.to), axis);
        s.from = {a.x, a.y};
        s.to = {b.x, b.y};
        reflectList(s.brush);
    }
    return r;
}

constexpr int kBackground = -1;
constexpr int kUnnamed = -2;  // components no object names: static

/// The motion an object was given, through its mirror_of link.
const Motion& ownMotion(const MotionBlurDocument& d, int spec, Motion& storage) {
    if (spec == kBackground) return d.background.motion;
    if (spec == kUnnamed) {
        storage = Motion{};
        return storage;
    }
    const ObjectSpec& o = d.objects[spec];
    if (o.mirrorOf.empty() || !d.mirror) return o.motion;
    for (const ObjectSpec& s : d.objects)
        if (s.id == o.mirrorOf) {
            storage = mirrored(s.motion, axisOf(*d.mirror));
            return storage;
        }
    return o.motion;
}

int followedSpec(const MotionBlurDocument& d) {
    for (std::size_t i = 0; i < d.objects.size(); ++i) {
        if (!d.follow.empty() ? d.objects[i].id == d.follow
                              : (d.objects[i].motion.type == MotionType::Vector || d.objects[i].motion.type == MotionType::Path))
            return static_cast<int>(i);
    }
    return -1;
}

Polyline difference(const Polyline& a, const Polyline& b) {
    int n = (a.size() == 2 && b.size() == 2) ? 2 : 65;
    Polyline ra = resampleCount(a, n), rb = resampleCount(b, n), out(n);
    for (int i = 0; i < n; ++i) out[i] = ra[i] - rb[i];
    return out;
}

Anchor anchorOf(const MotionBlurDocument& d, int spec, const Motion& m) {
    if (spec < 0 && d.camera == CameraMode::Panning) {  // the camera's exposure
        int f = followedSpec(d);
        if (f >= 0) return d.objects[f].motion.anchor;
    }
    return m.anchor;
}

std::vector<FieldAnnotation> annotationsOf(const Motion& m) {
    std::vector<FieldAnnotation> out;
    for (const FieldSegment& s : m.segments) {
        FieldAnnotation a;
        a.from = toPoint(s.from);
        a.to = toPoint(s.to);
        a.widthPx = s.widthPx;
        a.brush = toPoints(s.brush);
        a.brushWidthPx = s.brushWidthPx;
        out.push_back(std::move(a));
    }
    return out;
}

/// A float or half photo with its non-finite samples (NaN, ±Inf from a broken EXR) set to 0, or
/// an empty image when it has none (or is an integer photo): they would spread over every
/// kernel's footprint and poison GrabCut's colour models.
Image finiteCopy(ConstImageView photo) {
    if (photo.type() != PixelType::Float && photo.type() != PixelType::Half) return {};
    Image f = convert(photo, PixelType::Float);
    bool any = false;
    for (int y = 0; y < f.height(); ++y) {
        float* r = f.row<float>(y);
        for (int i = 0; i < f.width() * f.channels(); ++i)
            if (!std::isfinite(r[i])) {
                r[i] = 0.0f;
                any = true;
            }
    }
    return any ? std::move(f) : Image();
}

void scalePoint(std::vector<float>& p, float s) {
    for (float& v : p) v *= s;
}

void scalePoints(std::vector<std::vector<float>>& list, float s) {
    for (auto& p : list) scalePoint(p, s);
}

void scaleMotion(Motion& m, float s) {
    scalePoint(m.vector, s);
    scalePoints(m.path, s);
    for (FieldSegment& g : m.segments) {
        scalePoint(g.from, s);
        scalePoint(g.to, s);
        g.widthPx *= s;
        scalePoints(g.brush, s);
        g.brushWidthPx *= s;
    }
}

/// The document's motions and regions in the coordinates of the photo scaled by s (a proxy
/// render); the segmentation's inputs are not scaled: the labels are made at full size.
MotionBlurDocument scaledForProxy(MotionBlurDocument d, float s) {
    for (ObjectSpec& o : d.objects) {
        scalePoint(o.at, s);
        scaleMotion(o.motion, s);
    }
    scaleMotion(d.background.motion, s);
    for (HdrRegion& h : d.hdr) scalePoint(h.rect, s);
    if (d.mirror) {
        scalePoint(d.mirror->from, s);
        scalePoint(d.mirror->to, s);
    }
    d.minObjectPx = std::max(1, static_cast<int>(std::lround(d.minObjectPx * s * s)));
    return d;
}

}  // namespace

Polyline relativeTrajectory(const Motion& m) {
    Polyline p;
    if (m.type == MotionType::Vector && m.vector.size() == 2) {
        p = {glm::vec2(0.0f), toPoint(m.vector)};
    } else if (m.type == MotionType::Path && m.path.size() >= 2) {
        Polyline pts = toPoints(m.path);
        p = m.curve ? sampleCatmullRom(pts) : pts;
        glm::vec2 o = p.front();
        for (glm::vec2& q : p) q -= o;
    } else {
        p = {glm::vec2(0.0f), glm::vec2(0.0f)};
    }
    return p;
}

std::optional<Polyline> effectiveTrajectory(const MotionBlurDocument& d, int spec) {
    Motion storage;
    const Motion& m = ownMotion(d, spec, storage);
    if (m.type == MotionType::Field) return std::nullopt;
    Polyline rel = relativeTrajectory(m);
    if (d.camera == CameraMode::Panning) {
        int f = followedSpec(d);
        if (f >= 0 && d.objects[f].motion.type != MotionType::Field) {
            Motion fs;
            Polyline followed = relativeTrajectory(ownMotion(d, f, fs));
            rel = spec == f ? Polyline{glm::vec2(0.0f), glm::vec2(0.0f)} : difference(rel, followed);
        }
    }
    return anchorTrajectory(rel, anchorOf(d, spec, m));
}

namespace {

/// What the segmentation reads of a document; nullopt when it defines no layers (all background).
std::optional<LayerInput> layerInputOf(const MotionBlurDocument& d, ConstImageView photo, std::array<Image, 4> masks) {
    LayerInput li;
    li.photo = photo;
    if (!d.rect.empty()) li.rect = rectOf(d.rect);
    for (const LabelledScribble& sc : d.scribbles) li.scribbles.push_back({sc.label, toPoints(sc.points), sc.widthPx});
    li.importedMasks = std::move(masks);
    li.params = d.segmentation;
    li.edgeGrowPx = d.edgeGrowPx;
    bool anyLayerInput = !d.rect.empty() || !d.scribbles.empty();
    for (const Image& m : li.importedMasks) anyLayerInput |= !m.empty();
    if (!anyLayerInput) return std::nullopt;
    return li;
}

Expected<Image> labelsOrError(Expected<Image> labels, const JsonLocation& at) {
    if (!labels)
        return labels.error().kind == ErrorKind::Cancelled ? labels.error()
                                                           : Error::badInput(quoted(at.file) + ": " + labels.error().message);
    return labels;
}

/// The key of everything the segmentation reads but the scribbles: the session's key.
std::uint64_t segmentationInputsKey(const MotionBlurDocument& d, const LoadedDocument& doc) {
    CacheKey key;
    key.add(std::string_view("motionblur-segmentation-inputs 1"));
    key.addMedia(doc.resolve(d.photo.path));
    nlohmann::json j = writeFields(d);
    for (const char* field : {"rect", "masks", "segmentation", "edge_grow_px"}) key.addJson(j[field]);
    for (const MaskImport& m : d.masks) key.addMedia(doc.resolve(m.mask.path));
    return key.value();
}

}  // namespace

Expected<Image> documentLabels(const MotionBlurDocument& d, ConstImageView photo, std::array<Image, 4> masks,
                               const JsonLocation& at, Progress& progress) {
    auto li = layerInputOf(d, photo, std::move(masks));
    if (!li) return Image(photo.width(), photo.height(), 1, PixelType::U8);
    return labelsOrError(segmentLayers(*li, progress), at);
}

Expected<Scene> buildScene(const MotionBlurDocument& d, ConstImageView photo, std::array<Image, 4> masks,
                           const JsonLocation& at, Progress& progress) {
    auto labels = documentLabels(d, photo, std::move(masks), at, progress);
    if (!labels) return labels.error();
    return sceneFromLabels(d, std::move(*labels), at);
}

CacheKey labelsCacheKey(const MotionBlurDocument& d, const LoadedDocument& doc) {
    CacheKey key;
    key.add(std::string_view("motionblur-layers 1"));
    key.addMedia(doc.resolve(d.photo.path));
    nlohmann::json j = writeFields(d);
    for (const char* field : {"rect", "scribbles", "masks", "segmentation", "edge_grow_px"}) key.addJson(j[field]);
    for (const MaskImport& m : d.masks) key.addMedia(doc.resolve(m.mask.path));
    return key;
}

Expected<std::vector<int>> componentOwners(const MotionBlurDocument& d, const Components& comps, const JsonLocation& at,
                                           bool strict) {
    // Claim components: first the objects picked by a point, then whole-layer objects.
    const int nc = static_cast<int>(comps.list.size());
    std::vector<int> owner(nc, -1);  // index into d.objects
    for (std::size_t i = 0; i < d.objects.size(); ++i) {
        const ObjectSpec& o = d.objects[i];
        if (o.at.empty()) continue;
        int c = componentAt(comps, o.layer, toPoint(o.at));
        if (!strict && (c < 0 || owner[c] >= 0)) continue;
        JsonLocation oat = at.child("objects").child(i).child("at");
        if (c < 0) {
            char where[64];
            std::snprintf(where, sizeof where, "[%g, %g]", o.at[0], o.at[1]);
            return oat.error(std::string(where) + " is not on layer " + std::to_string(o.layer) +
                             " (the segmentation has no component of that layer there).");
        }
        if (owner[c] >= 0)
            return oat.error("picks the component object \"" + d.objects[owner[c]].id + "\" already picked.");
        owner[c] = static_cast<int>(i);
    }
    for (std::size_t i = 0; i < d.objects.size(); ++i) {
        const ObjectSpec& o = d.objects[i];
        if (!o.at.empty()) continue;
        for (int c = 0; c < nc; ++c)
            if (owner[c] < 0 && comps.list[c].layer == o.layer && comps.list[c].area >= d.minObjectPx) owner[c] = int(i);
    }
    // Small components join the object whose picked component's box holds their centre.
    for (int c = 0; c < nc; ++c) {
        if (owner[c] >= 0 || comps.list[c].area >= d.minObjectPx) continue;
        for (int b = 0; b < nc && owner[c] < 0; ++b) {
            if (owner[b] < 0 || comps.list[b].layer != comps.list[c].layer || comps.list[b].area < d.minObjectPx) continue;
            PixelRect r = comps.list[b].bounds;
            glm::vec2 q = comps.list[c].centre;
            if (q.x >= r.x0 - 8 && q.x < r.x1 + 8 && q.y >= r.y0 - 8 && q.y < r.y1 + 8) owner[c] = owner[b];
        }
    }
    return owner;
}

std::vector<FieldAnnotation> fieldAnnotations(const Motion& m) { return annotationsOf(m); }

Expected<Scene> sceneFromLabels(const MotionBlurDocument& d, Image labels, const JsonLocation& at) {
    Scene s;
    s.width = labels.width();
    s.height = labels.height();
    s.labels = std::move(labels);
    Components comps = layerComponents(s.labels.view());
    const int nc = static_cast<int>(comps.list.size());
    auto owners = componentOwners(d, comps, at, true);
    if (!owners) return owners.error();
    const std::vector<int>& owner = *owners;

    // Objects back to front: background, then by layer (document order inside a layer), with
    // `order` permuting the named objects among their slots.
    struct Entry {
        int layer, spec, rank;
    };
    std::vector<Entry> entries;
    for (std::size_t i = 0; i < d.objects.size(); ++i) entries.push_back({d.objects[i].layer, int(i), int(i)});
    std::vector<bool> unnamedLayer(5, false);
    for (int c = 0; c < nc; ++c)
        if (owner[c] < 0) unnamedLayer[comps.list[c].layer] = true;
    for (int k = 1; k <= 4; ++k)
        if (unnamedLayer[k]) entries.push_back({k, -k - 1, -1});  // unnamed: before the layer's named ones
    std::stable_sort(entries.begin(), entries.end(), [](const Entry& a, const Entry& b) {
        if (a.layer != b.layer) return a.layer < b.layer;
        return a.rank < b.rank;
    });
    if (!d.order.empty()) {
        std::vector<int> slots;
        for (std::size_t e = 0; e < entries.size(); ++e)
            if (entries[e].spec >= 0) slots.push_back(int(e));
        std::map<std::string, int> specOf;
        for (std::size_t i = 0; i < d.objects.size(); ++i) specOf[d.objects[i].id] = int(i);
        for (std::size_t i = 0; i < d.order.size(); ++i) entries[slots[i]].spec = specOf[d.order[i]];
    }
    s.objects.push_back({"background", 0, -1});
    std::vector<int> indexOfSpec(d.objects.size(), 0), indexOfUnnamed(5, 0);
    for (const Entry& e : entries) {
        int idx = static_cast<int>(s.objects.size());
        if (e.spec >= 0) {
            s.objects.push_back({d.objects[e.spec].id, d.objects[e.spec].layer, e.spec});
            indexOfSpec[e.spec] = idx;
        } else {
            int k = -e.spec - 1;
            s.objects.push_back({"layer" + std::to_string(k), k, -1});
            indexOfUnnamed[k] = idx;
        }
    }
    std::vector<std::uint16_t> compIndex(nc);
    for (int c = 0; c < nc; ++c)
        compIndex[c] = static_cast<std::uint16_t>(owner[c] >= 0 ? indexOfSpec[owner[c]] : indexOfUnnamed[comps.list[c].layer]);
    s.depth.assign(static_cast<std::size_t>(s.width) * s.height, 0);
    for (int y = 0; y < s.height; ++y) {
        const int* ids = comps.ids.ptr<int>(y);
        std::uint16_t* dp = s.depth.data() + static_cast<std::size_t>(y) * s.width;
        for (int x = 0; x < s.width; ++x)
            if (ids[x] >= 0) dp[x] = compIndex[ids[x]];
    }
    return s;
}

Expected<std::vector<LayerObject>> buildLayerObjects(const MotionBlurDocument& d, const Scene& scene,
                                                     const JsonLocation& at, Progress& progress) {
    if (d.camera == CameraMode::Panning) {
        int f = followedSpec(d);
        if (f >= 0 && d.objects[f].motion.type == MotionType::Field)
            return at.child("follow").error("names \"" + d.objects[f].id +
                                            "\", whose motion is a field; a panning camera follows a vector or a path.");
    }
    std::vector<LayerObject> out;
    for (std::size_t i = 0; i < scene.objects.size(); ++i) {
        const SceneObject& so = scene.objects[i];
        LayerObject lo;
        bool isBackground = i == 0;
        int spec = isBackground ? -1 : so.spec;
        bool unnamed = !isBackground && spec < 0;
        if (unnamed) spec = kUnnamed;
        Motion storage;
        const Motion& m = ownMotion(d, spec, storage);
        bool harris = isBackground ? d.background.harris : unnamed ? false : d.objects[spec].harris;
        if (!isBackground && !unnamed) {
            lo.trail = d.objects[spec].trail;
            lo.trailOpacity = d.objects[spec].trailOpacity;
        }
        if (m.type == MotionType::Field) {
            auto ann = annotationsOf(m);
            auto field = diffuseMotionField(scene.width, scene.height, ann, d.diffusion, progress);
            if (!field) return field.error();
            lo.field = std::move(*field);
            lo.fieldParams.streamline = m.integration == Integration::Streamline;
            lo.fieldParams.anchor = m.anchor;
        } else {
            Polyline traj = *effectiveTrajectory(d, spec);
            if (harris) {
                lo.kernels = harrisKernels(traj, d.psf);
            } else {
                Kernel k = psfFromPath(traj, d.psf);
                lo.kernels = {k, k, k};
            }
            glm::vec2 net = traj.back() - traj.front();
            if (std::hypot(net.x, net.y) < 0.5f && traj.size() >= 2) net = traj[1] - traj[0];
            float n = std::hypot(net.x, net.y);
            if (n > 1e-3f) lo.direction = net / n;
        }
        out.push_back(std::move(lo));
    }
    return out;
}

Expected<Image> renderPhoto(const MotionBlurDocument& d, ConstImageView photo, const ColorSpace& cs,
                            std::array<Image, 4> masks, const JsonLocation& at, Progress& progress) {
    Image finite = finiteCopy(photo);
    if (!finite.empty()) photo = finite.view();
    auto scene = buildScene(d, photo, std::move(masks), at, progress);
    if (!scene) return scene.error();
    auto objects = buildLayerObjects(d, *scene, at, progress);
    if (!objects) return objects.error();
    std::vector<HdrBox> boxes;
    for (const HdrRegion& h : d.hdr) boxes.push_back({rectOf(h.rect), h.threshold, h.exponent});
    Image linear = linearizeWithHdr(photo, cs, boxes);
    CompositeInput ci;
    ci.photo = linear.view();
    ci.depth = &scene->depth;
    ci.objects = std::move(*objects);
    ci.fill = d.revealedFill;
    return compositeLayers(ci, progress);
}

Status renderMotionBlur(const RenderJob& job, Progress& progress) {
    auto doc = readMotionBlurDocument(job.document);
    if (!doc) return doc.error();
    const MotionBlurDocument& d = *doc;
    auto kind = outputKindOf(job.output);
    if (!kind) return kind.error();
    if (*kind != OutputKind::Still)
        return Error::usage(quoted(job.output) + ": a motion blur render is one image; give a .png, .tif, .exr, .jpg or .hdr output.");
    std::string photoPath = job.document.resolve(d.photo.path);
    auto photo = readImage(photoPath);
    if (!photo) return photo.error();
    if (photo->channels() != 3 && photo->channels() != 4 && photo->channels() != 1)
        return job.document.at("/photo").error("has " + std::to_string(photo->channels()) +
                                               " channels; a photo has 1, 3 or 4.");
    Image rgb;
    if (photo->channels() == 1) {  // grey: the segmentation needs colour channels
        rgb = Image(photo->width(), photo->height(), 3, PixelType::Float);
        for (int y = 0; y < photo->height(); ++y)
            for (int x = 0; x < photo->width(); ++x)
                for (int c = 0; c < 3; ++c) rgb.at<float>(x, y, c) = sampleAsFloat(photo->view(), x, y, 0);
        if (photo->type() == PixelType::U8 || photo->type() == PixelType::U16) rgb = convert(rgb.view(), photo->type());
    }
    ConstImageView pv = rgb.empty() ? photo->view() : rgb.view();
    if (Status s = checkCoordinatesInPhoto(d, pv.width(), pv.height(), job.document.at()); !s) return s;
    Image finite = finiteCopy(pv);
    if (!finite.empty()) pv = finite.view();
    std::array<Image, 4> masks;
    for (std::size_t i = 0; i < d.masks.size(); ++i) {
        auto m = readImage(job.document.resolve(d.masks[i].mask.path));
        if (!m) return m.error();
        if (m->width() != pv.width() || m->height() != pv.height())
            return job.document.at("/masks/" + std::to_string(i) + "/mask")
                .error("is " + std::to_string(m->width()) + "x" + std::to_string(m->height()) + "; the photo is " +
                       std::to_string(pv.width()) + "x" + std::to_string(pv.height()) + ".");
        Image one(m->width(), m->height(), 1, PixelType::Float);
        for (int y = 0; y < m->height(); ++y)
            for (int x = 0; x < m->width(); ++x) one.at<float>(x, y) = sampleAsFloat(m->view(), x, y, 0);
        masks[d.masks[i].layer - 1] = std::move(one);
    }
    // The label image: from the project's cache when the segmentation's inputs are unchanged.
    CacheKey key = labelsCacheKey(d, job.document);
    fs::path cacheFolder = documentCacheFolder(job.document);
    const std::string cacheKind = "motionblur-layers";
    Image labels;
    if (auto entry = findCacheEntry(cacheFolder, cacheKind, key)) {
        auto cached = readImage((*entry / "labels.png").string());
        if (cached && cached->width() == pv.width() && cached->height() == pv.height() && cached->channels() == 1 &&
            cached->type() == PixelType::U8)
            labels = std::move(*cached);
    }
    if (labels.empty()) {
        bool segments = !d.rect.empty() || !d.scribbles.empty();
        // Through the editing session: a document that only adds scribbles to the last one
        // segmented in this process updates it incrementally (selection_session.h).
        auto li = layerInputOf(d, pv, std::move(masks));
        auto made = li ? labelsOrError(sessionLayers(*li, segmentationInputsKey(d, job.document), progress), job.document.at())
                       : Expected<Image>(Image(pv.width(), pv.height(), 1, PixelType::U8));
        if (!made) return made.error();
        labels = std::move(*made);
        if (segments) {  // imported masks alone are cheaper to read than a cache entry
            if (auto writer = CacheEntryWriter::begin(cacheFolder, cacheKind, key)) {
                if (writeImage((writer->dir() / "labels.png").string(), labels.view()).ok())
                    (void)writer->commit({{"width", labels.width()}, {"height", labels.height()}});
            }
        }
    }
    keepSelection(key.value(), labels);  // the studio's selection overlay shows these
    // A proxy: the full-size labels (the user's selection, cached for the full render that
    // follows) and the photo shrunk, the motions scaled with them.
    const double scale = std::clamp(job.options.scale, 1e-3, 1.0);
    const MotionBlurDocument proxy = scale < 1.0 ? scaledForProxy(d, static_cast<float>(scale)) : MotionBlurDocument{};
    const MotionBlurDocument& used = scale < 1.0 ? proxy : d;
    Image smallPhoto;
    if (scale < 1.0) {
        const int w = std::max(1, static_cast<int>(std::lround(pv.width() * scale)));
        const int h = std::max(1, static_cast<int>(std::lround(pv.height() * scale)));
        labels = resized(labels.view(), w, h, Resample::Nearest);
        smallPhoto = resized(pv, w, h, Resample::Area);
        pv = smallPhoto.view();
    }
    auto scene = sceneFromLabels(used, std::move(labels), job.document.at());
    if (!scene) return scene.error();
    auto objects = buildLayerObjects(used, *scene, job.document.at(), progress);
    if (!objects) return objects.error();
    std::vector<HdrBox> boxes;
    for (const HdrRegion& h : used.hdr) boxes.push_back({rectOf(h.rect), h.threshold, h.exponent});
    Image linear = linearizeWithHdr(pv, d.photo.effectiveColorSpace(), boxes);
    CompositeInput ci;
    ci.photo = linear.view();
    ci.depth = &scene->depth;
    ci.objects = std::move(*objects);
    ci.fill = used.revealedFill;
    auto choice = gpu::parseGpuChoice(job.options.gpu);
    if (!choice) return choice.error();
    auto context = gpu::acquire(*choice, !job.options.quiet);  // null: the CPU path
    if (!context) return context.error();
    ci.gpu = *context;
    auto out = compositeLayers(ci, progress);
    if (!out) return out.error();
    auto sink = openSink(job.document, job.output, out->width(), out->height(), 24.0);
    if (!sink) return sink.error();
    if (Status s = (*sink)->write(0, out->view()); !s) return s;
    return (*sink)->finish();
}

Expected<std::vector<DemoProject>> makeMotionBlurDemo(const fs::path& folder, Progress& progress) {
    fs::path media = folder / "media";
    std::error_code ec;
    fs::create_directories(media, ec);
    if (ec) return Error::badInput(quoted(media.string()) + ": could not create the folder (" + ec.message() + ").");
    Image linear = renderSamplePhoto(640, 360);
    encodeInPlace(linear.view(), ColorSpace::srgb());
    if (Status s = writeImage((media / "street.png").string(), convert(linear.view(), PixelType::U8)); !s) return s.error();
    if (!progress.step("demo photo", 1, 1)) return Error::cancelled();

    using nlohmann::json;
    json segmentation = {
        {"rect", {130, 150, 420, 310}},
        {"scribbles",
         json::array({{{"label", "background"}, {"width_px", 10}, {"points", {{140, 160}, {410, 160}}}},
                      {{"label", "background"}, {"width_px", 10}, {"points", {{140, 300}, {300, 300}}}},
                      {{"label", "layer1"}, {"width_px", 8}, {"points", {{160, 235}, {250, 235}, {320, 215}}}},
                      {{"label", "layer1"}, {"width_px", 6}, {"points", {{190, 262}, {190, 274}}}},
                      {{"label", "layer1"}, {"width_px", 6}, {"points", {{250, 185}, {300, 185}}}},
                      {{"label", "layer1"}, {"width_px", 5}, {"points", {{316, 270}, {322, 281}}}},
                      {{"label", "layer2"}, {"width_px", 10}, {"points", {{350, 255}, {395, 270}}}}})}};
    json objects = json{{"photo", {{"path", "media/street.png"}}},
                        {"objects",
                         json::array({{{"id", "car"}, {"layer", 1}, {"at", {240, 240}},
                                       {"motion", {{"type", "vector"}, {"vector", {60, 0}}, {"anchor", "end"}}}},
                                      {{"id", "ball"}, {"layer", 2}, {"at", {372, 262}},
                                       {"motion", {{"type", "path"}, {"curve", true},
                                                   {"path", {{340, 230}, {356, 250}, {372, 262}, {390, 252}}}}}}})},
                        {"hdr", json::array({{{"rect", {370, 215, 400, 245}}}})}};
    objects.update(segmentation);
    json panning = json{{"photo", {{"path", "media/street.png"}}},
                        {"camera", "panning"},
                        {"follow", "car"},
                        {"objects",
                         json::array({{{"id", "car"}, {"layer", 1}, {"motion", {{"type", "vector"}, {"vector", {50, 0}}}}},
                                      {{"id", "ball"}, {"layer", 2}, {"at", {372, 262}},
                                       {"motion", {{"type", "vector"}, {"vector", {50, 0}}}}, {"trail", false}}})}};
    panning.update(segmentation);
    std::string a = (folder / "motionblur-objects.json").string(), b = (folder / "motionblur-panning.json").string();
    if (Status s = saveDocument(a, "motionblur", objects); !s) return s.error();
    if (Status s = saveDocument(b, "motionblur", panning); !s) return s.error();
    return std::vector<DemoProject>{{a, "motionblur-objects.png"}, {b, "motionblur-panning.png"}};
}

}  // namespace tl::motionblur
