#pragma once
// Helpers of the shutter tests: a clip written as an EXR or PNG sequence and a project around it.
#include <string>

#include "core/document/document.h"
#include "core/document/mode_registry.h"
#include "core/image/image.h"
#include "core/io/image_io.h"
#include "core/progress.h"
#include "shutter/render.h"
#include "support/test_support.h"

namespace tl::shutter::test {

/// A deterministic moving pattern: frame f is a noise texture shifted right by 2f pixels plus a
/// bright square moving 3 px a frame; linear float RGB in 0…1.
inline Image patternFrame(int w, int h, int f) {
    Image img(w, h, 3, PixelType::Float);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < 3; ++c) {
                float v = tl::test::noiseSample(7 + c, ((x - 2 * f) % w + w) % w, y, c, 0.05f, 0.6f);
                int sx = (3 * f) % w;
                if (x >= sx && x < sx + 8 && y >= h / 3 && y < h / 3 + 8) v = 0.95f;
                img.at<float>(x, y, c) = v;
            }
    return img;
}

/// Writes `frames` frames as clip.####.exr (half) into dir; returns the pattern.
inline std::string writeExrClip(const tl::test::ScratchDir& dir, int w, int h, int frames) {
    for (int f = 0; f < frames; ++f)
        EXPECT_TRUE(writeImage(dir.file("clip." + std::to_string(1001 + f) + ".exr"), convert(patternFrame(w, h, f), PixelType::Half)).ok());
    return "clip.####.exr";
}

inline std::string writeProject(const tl::test::ScratchDir& dir, nlohmann::json fields, const std::string& name = "shot.shutter.json") {
    std::string project = dir.file(name);
    EXPECT_TRUE(saveDocument(project, "shutter", fields).ok());
    return project;
}

inline Status render(const std::string& project, const std::string& out, RenderOptions o = {}) {
    auto doc = loadDocument(project);
    if (!doc) return doc.error();
    SilentProgress progress;
    o.quiet = true;
    if (o.gpu == "auto") o.gpu = "none";
    return renderShutter(RenderJob{*doc, out, o}, progress);
}

}  // namespace tl::shutter::test
