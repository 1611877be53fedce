#pragma once
// The capture bundle: what `timelight lightpaint prepare` makes from the capture video(s) and
// every render reads (dissertation 2.3.1's output, the lighting images L_i with their light
// positions p_i). A folder:
//
//   bundle.json        {"format": "timelight-lightpaint-capture", "version": 1, "width", "height",
//                       "linearization": {"gamma", "white"}, "layers": [{"video", "frames", "fps",
//                       "ambient_frames", "ambient": "ambient_0.exr"}], "lights": [{"file", "x",
//                       "y", "size", "pass", "person", "layer", "first_frame", "frame_count",
//                       "occluded"}], "params": {...}, "problems": [{"kind", "message", "layer",
//                       "frames"}]}
//   ambient_K.exr      the ambient image A of layer K per frame (linear float RGB)
//   guide_K.exr        the trimmed-mean guide of layer K (linear, for inspection)
//   L/NNNNNN.tll       one lighting image (version 2): the light's own added light in linear
//                      units of one frame's exposure, the light source filled in, stored at
//                      reduced precision and compressed (capture/light_codec.h)
//   L/NNNNNN.half      the same in a version 1 bundle: width × height × 3 little-endian IEEE
//                      half floats, no header (its shape is in bundle.json)
//
// Version 2 lighting images are decoded on first use into the process's frame cache
// (core/cache/frame_cache.h, its memory budget shared with the decoded video frames) and served
// from there; version 1's are memory-mapped read-only (mmap). Either way opening a bundle costs
// nothing per image and a render's resident memory is bounded by what it touches (version 2: by
// the cache's budget), not by the capture's length. Size on disk, 1080p at 30 fps (a minute is
// at most 1800 images, less after near-duplicate positions are merged): version 1 takes 6 bytes
// per pixel, 22 GB per minute; version 2 a tenth to a quarter of it (docs/lightpaint.md has the
// measured sizes, decode times and errors).
//
// Versions: this build writes version 2 (or version 1 when asked for raw storage) and reads
// both; any other version is refused with a message saying to run prepare again.
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <glm/vec2.hpp>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/image/image.h"
#include "lightpaint/capture/light_codec.h"
#include "lightpaint/capture/linearize.h"

namespace tl::lightpaint {

constexpr int kBundleVersion = 2;        // what prepare writes
constexpr int kRawBundleVersion = 1;     // raw halves: still read, written on request (LightStorage::Raw)
constexpr const char* kBundleFormat = "timelight-lightpaint-capture";

enum class Side { Left, Right };  // where the person is (the lighting image is valid on the other side)

struct CapturedLight {
    std::string file;      // relative to the bundle folder
    glm::vec2 position{0.0f};
    float size = 0.0f;     // px, equivalent diameter of the saturated region
    int pass = 0;          // 0: left → right, 1: back
    Side person = Side::Left;
    int layer = 0;         // depth layer (one per video)
    int firstFrame = 0;    // video frame (of its layer's video)
    int frameCount = 1;    // frames merged into it
    bool occluded = false; // the light was hidden; position interpolated
};

/// Something the preparation noticed in one video that the artist should know, with the frames
/// concerned (bundle.json "problems"; absent in bundles made before it was recorded).
struct PreparationProblem {
    std::string kind;         // "light-lost", "light-hidden", "person-side-guessed"
    std::string message;      // one sentence for the artist
    int layer = 0;            // the video (depth layer)
    std::vector<int> frames;  // its frames
};

struct CaptureLayer {
    std::string video;
    int frames = 0;
    double fps = 0.0;
    int ambientFrames = 0;
    std::string ambient;   // file
};

/// How prepare stores the lighting images: compressed (version 2, the default) or raw halves
/// (version 1: exact, four to ten times larger; for comparisons and for whoever wants it).
enum class LightStorage { Compressed, Raw };

/// A lighting image held for reading: `view` (Half RGB) stays valid while this lives.
struct LightImage {
    ConstImageView view;
    std::shared_ptr<const Image> hold;  // the decoded image (version 2); null for a mapped file
};

/// An opened bundle: metadata in memory, lighting images mapped (version 1) or decoded into the
/// frame cache on first use (version 2).
class CaptureBundle {
public:
    static Expected<std::shared_ptr<CaptureBundle>> open(const std::filesystem::path& folder);
    ~CaptureBundle();
    CaptureBundle(const CaptureBundle&) = delete;
    CaptureBundle& operator=(const CaptureBundle&) = delete;

    int width() const { return m_width; }
    int height() const { return m_height; }
    const std::vector<CapturedLight>& lights() const { return m_lights; }
    const std::vector<CaptureLayer>& layers() const { return m_layers; }
    const std::vector<PreparationProblem>& problems() const { return m_problems; }
    const Linearization& linearization() const { return m_lin; }
    const std::filesystem::path& folder() const { return m_folder; }
    /// The ambient image per frame of layer 0 (float RGB).
    const Image& ambient() const { return m_ambient; }
    int version() const { return m_version; }
    /// Lighting image i (Half RGB): a view of the mapped file, or the decoded file from the frame
    /// cache (decoded now when it is not there). Errors: a damaged file (named, with the command
    /// to run). Thread-safe.
    Expected<LightImage> light(int i) const;
    /// How many lighting images a caller may hold at once without pushing the frame cache past
    /// its budget (decoded images: half the budget's worth; mapped ones: all).
    int lightsToHoldAtOnce() const;
    /// Bytes of lighting image i's file.
    std::size_t lightFileBytes(int i) const { return m_maps[i].bytes; }

private:
    CaptureBundle() = default;
    Expected<Image> decode(int i) const;
    std::filesystem::path m_folder;
    int m_version = 0;
    std::string m_cacheId;  // the frame cache's source id of this bundle's decoded images
    int m_width = 0, m_height = 0;
    Linearization m_lin;
    std::vector<CapturedLight> m_lights;
    std::vector<CaptureLayer> m_layers;
    std::vector<PreparationProblem> m_problems;
    Image m_ambient;
    struct Mapping {
        void* data = nullptr;
        std::size_t bytes = 0;
    };
    std::vector<Mapping> m_maps;
    std::vector<LightFileLayout> m_layouts;  // version 2
};

/// Write one lighting image (Float or Half RGB): compressed (a .tll file) or as raw halves (a
/// .half file). Not atomic: the bundle folder itself appears atomically.
Status writeLightFile(const std::filesystem::path& path, ConstImageView rgb, LightStorage storage = LightStorage::Compressed);

/// The lighting image file name of image `index`: "L/000003.tll" (or ".half" when raw).
std::string lightFileName(int index, LightStorage storage);

/// bundle.json text for the metadata (the version that goes with `storage`).
nlohmann::json bundleManifest(LightStorage storage, int width, int height, const Linearization& lin, const std::vector<CaptureLayer>& layers,
                              const std::vector<CapturedLight>& lights, const nlohmann::json& params,
                              const std::vector<PreparationProblem>& problems = {});

}  // namespace tl::lightpaint
