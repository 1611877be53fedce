#pragma once
// Compositing of retimed objects (dissertation 5.3.2), evaluated on the fly for each output frame t:
//
//   F_o(t) = V_o(τ_o(t)) moved by the object's spatial shift s_o(t),  A_o(t) = M_o(τ_o(t)) moved alike
//   A_B(t) = Π_o (1 − M_o(t))   (every object, removed ones and originals of duplicates included once)
//   B(t)   = A_B(t) · V(t)
//   P(t)   = F_o(t) of the topmost object (compositing order, front to back) with A_o(t) ≥ ½, else B(t)
//
// A pixel with no object and A_B < ½ is a mismatch (a hole R must fill, 5.3.3). Objects with a
// shutter are not part of P's "topmost" rule: after the holes are filled they are alpha-blended
// in order (back to front) with their filtered alpha as weight (5.3.4).
//
// A fractional τ takes round(τ) ("nearest") or, with "interpolated", the flow in-between of the
// object's premultiplied RGBA layers at ⌊τ⌋ and ⌈τ⌉ (vision/interpolate.h, the flow of the two
// full frames from the flow cache). A shift moves by bilinear resampling (exact for whole pixels).
// With a moving camera (static_camera false) the layer of input frame k is first aligned to
// output frame t by the background homography k → t (reconstruct/fill.h BackgroundAligner), so a
// delayed object stays where it was in the scene while the camera pans.
// Values are linear light; F is straight colour, A in 0…1.
#include <map>
#include <memory>
#include <vector>

#include "retime/document.h"
#include "retime/masks/mask_store.h"

namespace tl::retime {

struct ObjectLayer {
    FramePtr frame;       // the clip's frame itself when the layer is a plain nearest sample
    Image owned;          // else the layer's own colour
    FramePtr mask;        // the U8 mask itself for a plain nearest sample (alpha is then empty)
    Image alpha;          // else 1 channel float 0…1
    double tau = 0;
    /// Straight colour, the clip's channel count, float.
    ConstImageView colour() const { return frame ? frame->view() : owned.view(); }
    /// The alpha as float (made from the mask when the layer holds one).
    Image alphaImage() const;
};

struct CompositeFrame {
    Image preview;     // P(t): float, holes black
    Image mismatch;    // U8 255 on the holes
    Image background;  // U8 255 where A_B(t) ≥ ½ (the masks are binary: no original object there)
};

/// The data of the 3D mismatch volume the editor shows (5.3.2, Fig. 5.4): per output frame the
/// mismatch mask, the union of the objects' new alphas and the selected object's new positions.
struct MismatchSlice {
    Image mismatch;   // U8
    Image objects;    // U8, 255 where any object's A_o(t) ≥ ½
    Image selected;   // U8, 255 where the selected object's A_o(t) ≥ ½ (empty when none selected)
};

class BackgroundAligner;

class RetimeScene {
public:
    RetimeScene(const RetimeDocument& d, RetimeClip& clip, MaskSet& masks) : m_d(d), m_clip(clip), m_masks(masks) {}
    const RetimeDocument& document() const { return m_d; }
    RetimeClip& clip() { return m_clip; }
    MaskSet& masks() { return m_masks; }
    int frameCount() const { return m_clip.info().frameCount; }
    /// With a moving camera, an object's layer from input frame k is moved into output frame t by
    /// the background homography k → t, so a retimed object keeps its place in the scene rather
    /// than its place in the picture (null: image-space layers, the static-camera case).
    void setAligner(BackgroundAligner* aligner) { m_aligner = aligner; }

    /// F_o(t), A_o(t) of object index o (removed objects: alpha 0). Shutter objects are filtered.
    Expected<ObjectLayer> layer(int o, int t, Progress& progress);
    /// A_B(t).
    Expected<Image> backgroundAlpha(int t);
    /// The union of the original masks at input frame f, U8 (what the background motion ignores).
    Expected<Image> objectUnion(int f);
    /// P(t), the mismatches and A_B (shutter objects left out: see blendShutterObjects).
    Expected<CompositeFrame> composite(int t, Progress& progress);
    /// Blend the shutter objects onto `frame` in order, back to front.
    Status blendShutterObjects(int t, ImageView frame, Progress& progress);
    Expected<MismatchSlice> mismatchSlice(int t, int selectedObject, Progress& progress);

private:
    Expected<ObjectLayer> sampled(int o, int t, double tau, glm::vec2 shift, Progress& progress);
    Expected<ObjectLayer> shutterLayer(int o, int t, double tau, glm::vec2 shift, Progress& progress);
    const RetimeDocument& m_d;
    RetimeClip& m_clip;
    MaskSet& m_masks;
    BackgroundAligner* m_aligner = nullptr;
};

/// out(p) = image(p − shift), bilinear, zero outside (any channel count): float, or the image's
/// own sample type for a whole-pixel shift (rows copied).
Image shiftImage(ConstImageView image, glm::vec2 shift);

/// The first object of the document's list shown at pixel (x, y) of output frame t (its alpha
/// there ≥ ½), or −1: what a click on the frame picks.
Expected<int> objectAt(RetimeScene& scene, int t, int x, int y, Progress& progress);

/// The outline (a closed polygon, pixels) of the hole of a U8 mismatch mask that holds pixel
/// (x, y), grown by `growPx` over its edge so the fill covers the hole's mixed border; empty when
/// (x, y) is not in a hole.
std::vector<glm::vec2> holeOutline(ConstImageView mismatch, int x, int y, int growPx = 2);

/// The object's speed ρ at output time t (the slope of its time map).
double objectSpeed(const RetimeObject& o, double t);

}  // namespace tl::retime
