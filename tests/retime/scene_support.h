#pragma once
// The ground-truth scene of the retime tests on disk: the sample scene's clip (linear half EXR),
// its true masks (8-bit PNG sequences) and helpers to render projects over it and read the
// output back.
#include <cmath>
#include <memory>
#include <optional>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/document/document.h"
#include "core/document/mode_registry.h"
#include "core/io/image_io.h"
#include "retime/composite.h"
#include "retime/masks/mask_store.h"
#include "retime/render.h"
#include "retime/sample_scene.h"
#include "support/test_support.h"

namespace tl::retime::test_scene {

inline std::string numbered(const std::string& stem, int f, const char* ext) {
    char b[64];
    std::snprintf(b, sizeof b, "%s.%04d.%s", stem.c_str(), 1001 + f, ext);
    return b;
}

/// Writes clip.####.exr, a.####.png and b.####.png for the scene into dir.
inline void writeScene(const test::ScratchDir& dir, const SampleSceneParams& p, const std::string& stem = "clip") {
    for (int f = 0; f < p.frames; ++f) {
        SampleFrame s = renderSampleScene(p, f, f, f);
        ASSERT_TRUE(writeImage(dir.file(numbered(stem, f, "exr")), convert(s.colour.view(), PixelType::Half)).ok());
        ASSERT_TRUE(writeImage(dir.file(numbered(stem + "_a", f, "png")), s.maskA).ok());
        ASSERT_TRUE(writeImage(dir.file(numbered(stem + "_b", f, "png")), s.maskB).ok());
    }
}

/// A project over the scene whose objects use the true masks (so compositing is tested alone).
inline nlohmann::json projectWithTrueMasks(nlohmann::json a, nlohmann::json b, const std::string& stem = "clip") {
    a["id"] = "a";
    a["masks"] = {{"path", stem + "_a.####.png"}};
    b["id"] = "b";
    b["masks"] = {{"path", stem + "_b.####.png"}};
    return {{"input", {{"path", stem + ".####.exr"}, {"color_space", "linear"}}}, {"objects", {a, b}}};
}

/// The engine's objects for a project: document, clip, masks (propagated first unless
/// noPrepare) and the scene.
struct OpenedProject {
    LoadedDocument doc;
    RetimeDocument d;
    std::unique_ptr<RetimeClip> clip;
    std::optional<MaskSet> masks;
    std::unique_ptr<RetimeScene> scene;
};
inline std::unique_ptr<OpenedProject> openProject(const std::string& project, bool noPrepare = false) {
    auto o = std::make_unique<OpenedProject>();
    auto doc = loadDocument(project);
    EXPECT_TRUE(doc.ok());
    o->doc = *doc;
    auto d = readRetimeDocument(o->doc);
    EXPECT_TRUE(d.ok()) << (d.ok() ? "" : d.error().message);
    o->d = *d;
    auto clip = RetimeClip::open(o->doc, o->d);
    EXPECT_TRUE(clip.ok());
    o->clip = std::move(*clip);
    SilentProgress progress;
    auto masks = MaskSet::open(o->doc, o->d, *o->clip, noPrepare, progress);
    EXPECT_TRUE(masks.ok()) << (masks.ok() ? "" : masks.error().message);
    o->masks.emplace(std::move(*masks));
    o->scene = std::make_unique<RetimeScene>(o->d, *o->clip, *o->masks);
    return o;
}

inline Status renderProject(const std::string& project, const std::string& out, RenderOptions o = {}) {
    auto doc = loadDocument(project);
    if (!doc) return doc.error();
    SilentProgress progress;
    return renderRetime(RenderJob{*doc, out, o}, progress);
}

/// Output frames out_0000.exr... read back as float.
inline std::vector<Image> readOutput(const test::ScratchDir& dir, int first, int last, const std::string& stem = "out") {
    std::vector<Image> out;
    for (int t = first; t <= last; ++t) {
        char b[64];
        std::snprintf(b, sizeof b, "%s_%04d.exr", stem.c_str(), t);
        auto im = readImage(dir.file(b));
        EXPECT_TRUE(im.ok()) << b;
        out.push_back(im.ok() ? convert(im->view(), PixelType::Float) : Image());
    }
    return out;
}

/// PSNR (peak 1) over the pixels where `select` (U8) is set (or unset, with invert).
inline double maskedPsnr(ConstImageView a, ConstImageView b, ConstImageView select, bool invert, long* count = nullptr) {
    double se = 0;
    long n = 0;
    for (int y = 0; y < a.height(); ++y)
        for (int x = 0; x < a.width(); ++x) {
            const bool s = select.at<std::uint8_t>(x, y) != 0;
            if (s == invert) continue;
            for (int c = 0; c < 3; ++c) {
                const double d = sampleAsFloat(a, x, y, c) - sampleAsFloat(b, x, y, c);
                se += d * d;
            }
            ++n;
        }
    if (count) *count = n;
    if (n == 0) return 1e9;
    const double mse = se / (3.0 * n);
    return mse <= 0 ? 1e9 : 10.0 * std::log10(1.0 / mse);
}

/// The truth of a frame, half-quantized like the clip.
inline Image truthFrame(const SampleSceneParams& p, double t, double tA, double tB, bool showA = true, bool showB = true) {
    SampleFrame s = renderSampleScene(p, t, tA, tB, showA, showB);
    return convert(convert(s.colour.view(), PixelType::Half).view(), PixelType::Float);
}

}  // namespace tl::retime::test_scene
