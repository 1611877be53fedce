#pragma once
// The capture bundle: what `timelight lightpaint prepare` makes from the capture video(s) and
// every render reads (dissertation 2.3.1's output, the lighting images L_i with their light
// positions p_i). A folder:
//
//   bundle.json        {"format": "timelight-lightpaint-capture", "version": 1, "width", "height",
//                       "linearization": {"gamma", "white"}, "layers": [{"video", "frames", "fps",
//                       "ambient_frames", "ambient": "ambient_0.exr"}], "lights": [{"file", "x",
//                       "y", "size", "pass", "person", "layer", "first_frame", "frame_count",
//                       "occluded"}], "params": {...}}
//   ambient_K.exr      the ambient image A of layer K per frame (linear float RGB)
//   guide_K.exr        the trimmed-mean guide of layer K (linear, for inspection)
//   L/NNNNNN.half      one lighting image: width × height × 3 little-endian IEEE half floats, no
//                      header (its shape is in bundle.json), the light's own added light in
//                      linear units of one frame's exposure, the light source filled in
//
// The lighting images are memory-mapped read-only (mmap): the operating system pages them in on
// demand and may drop them again, so opening a bundle costs nothing per image and a render's
// resident memory is bounded by what it touches, not by the capture's length. Size on disk:
// 6 bytes per pixel per kept image: 3.1 MB per 960x540 image, 12.4 MB per 1080p one; at 30 fps
// a minute of capture is at most 1800 images, 5.6 GB (960x540) or 22 GB (1080p), less after
// near-duplicate positions are merged (merge_px, consecutive frames of the same pass).
//
// Versions: this build writes and reads version 1; any other version is refused with a message
// saying to run prepare again.
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <glm/vec2.hpp>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/image/image.h"
#include "lightpaint/capture/linearize.h"

namespace tl::lightpaint {

constexpr int kBundleVersion = 1;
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

struct CaptureLayer {
    std::string video;
    int frames = 0;
    double fps = 0.0;
    int ambientFrames = 0;
    std::string ambient;   // file
};

/// An opened bundle: metadata in memory, lighting images mapped.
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
    const Linearization& linearization() const { return m_lin; }
    const std::filesystem::path& folder() const { return m_folder; }
    /// The ambient image per frame of layer 0 (float RGB).
    const Image& ambient() const { return m_ambient; }
    /// Lighting image i (half RGB), a view of the mapped file.
    ConstImageView light(int i) const;

private:
    CaptureBundle() = default;
    std::filesystem::path m_folder;
    int m_width = 0, m_height = 0;
    Linearization m_lin;
    std::vector<CapturedLight> m_lights;
    std::vector<CaptureLayer> m_layers;
    Image m_ambient;
    struct Mapping {
        void* data = nullptr;
        std::size_t bytes = 0;
    };
    std::vector<Mapping> m_maps;
};

/// Write one lighting image (Float or Half RGB) as a .half file (not atomic: the bundle folder
/// itself appears atomically).
Status writeLightFile(const std::filesystem::path& path, ConstImageView rgb);

/// bundle.json text for the metadata.
nlohmann::json bundleManifest(int width, int height, const Linearization& lin, const std::vector<CaptureLayer>& layers,
                              const std::vector<CapturedLight>& lights, const nlohmann::json& params);

}  // namespace tl::lightpaint
