#pragma once
// Rendering a motion blur document (motionblur/document.h): the photo is read and linearized
// (with its HDR regions expanded), its layers segmented (or imported), split into objects,
// ordered back to front, each object given its kernel or field (after the mirror axis and the
// camera mode have made its effective motion), and composited (composite.h). The output is one
// image (.png .tif .exr .jpg .hdr). The same functions serve the command line, the studio and
// the tests.
//
// Camera modes. Static: each motion is as drawn. Panning: the camera follows one object
// (`follow`, default the first object with a vector or path motion): that object is sharp, and
// every other object and the background move by their own motion minus the followed one's,
// sampled at equal fractions of the exposure, so a static background streaks against it.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/cache/disk_cache.h"
#include "core/document/mode_registry.h"
#include "motionblur/composite.h"
#include "motionblur/document.h"
#include "motionblur/fields.h"
#include "motionblur/segmentation.h"

namespace tl::motionblur {

struct SceneObject {
    std::string id;     // "background", a document id, or "layerK" for unnamed components
    int layer = 0;
    int spec = -1;      // index into document.objects; −1: background or unnamed
};

/// The photo's layers and objects: labels (U8 0–4), per-pixel object index (back to front) and
/// the objects in that order ([0] is the background).
struct Scene {
    int width = 0, height = 0;
    Image labels;
    std::vector<std::uint16_t> depth;
    std::vector<SceneObject> objects;
};

/// Segment (or import) the layers and make the objects. `masks` are the imported masks per
/// layer (empty where not imported). Errors name the document's JSON pointer.
Expected<Scene> buildScene(const MotionBlurDocument& d, ConstImageView photo, std::array<Image, 4> masks,
                           const JsonLocation& at, Progress& progress);

/// The two halves of buildScene: the label image (segmentation or imported masks; all zero
/// when the document defines no layers), and the objects made from it.
Expected<Image> documentLabels(const MotionBlurDocument& d, ConstImageView photo, std::array<Image, 4> masks,
                               const JsonLocation& at, Progress& progress);
Expected<Scene> sceneFromLabels(const MotionBlurDocument& d, Image labels, const JsonLocation& at);

/// Which document object owns each component of `comps` (index into d.objects, −1: none; a
/// component no object owns is a static object of its layer): the objects picked by a point,
/// then whole-layer objects, then components below min_object_px join the object whose picked
/// component's box (+8 px) holds their centre. `strict`: an object whose point is on no component
/// of its layer, or on one another object picked, is an error naming `at`; otherwise it picks
/// nothing (the studio's overlay, while a selection is being segmented again).
Expected<std::vector<int>> componentOwners(const MotionBlurDocument& d, const Components& comps, const JsonLocation& at,
                                           bool strict = true);

/// The annotations of a field motion, as the render diffuses them (fields.h).
std::vector<FieldAnnotation> fieldAnnotations(const Motion& m);

/// The cache key of a document's label image: the photo's and the masks' identities and every
/// field the segmentation reads (rect, scribbles, masks, segmentation, edge_grow_px).
CacheKey labelsCacheKey(const MotionBlurDocument& d, const LoadedDocument& doc);

/// The displacement trajectory of a motion relative to its start (before anchoring).
Polyline relativeTrajectory(const Motion& m);

/// The motion of object `spec` (−1: the background, −2: a component no object names) after the mirror axis and the
/// camera mode, as an anchored trajectory; nullopt for a field motion.
std::optional<Polyline> effectiveTrajectory(const MotionBlurDocument& d, int spec);

/// The compositor's objects for a scene. Errors: cancellation, a panning camera that follows a
/// field motion.
Expected<std::vector<LayerObject>> buildLayerObjects(const MotionBlurDocument& d, const Scene& scene,
                                                     const JsonLocation& at, Progress& progress);

/// The whole engine on a photo already in memory (encoded as stored, tagged `cs`): linear Float
/// 3-channel result. Non-finite samples of a float photo are taken as 0 (as renderMotionBlur does).
Expected<Image> renderPhoto(const MotionBlurDocument& d, ConstImageView photo, const ColorSpace& cs,
                            std::array<Image, 4> masks, const JsonLocation& at, Progress& progress);

/// Renders a document to job.output. The label image is kept in the project's cache folder
/// ("<project>.cache/motionblur-layers/", keyed by labelsCacheKey), so a render that changes
/// only motions or effects does not segment again; an entry that cannot be written is skipped.
Status renderMotionBlur(const RenderJob& job, Progress& progress);

/// Write the demo photo and projects into `folder`.
Expected<std::vector<DemoProject>> makeMotionBlurDemo(const std::filesystem::path& folder, Progress& progress);

}  // namespace tl::motionblur
