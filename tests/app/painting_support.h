#pragma once
// A light painting project on a small synthetic capture, open in the studio: shared by the
// studio tests of the light painting page.
#include "app/main_window.h"
#include "app/project_view.h"
#include "core/document/document.h"
#include "lightpaint/sample_capture.h"
#include "studio_support.h"
#include "support/test_support.h"

namespace tl {

/// A light painting on a small synthetic capture (160x90), saved in `dir`, open in the studio
/// with its capture prepared and its first preview shown; null when that failed.
inline app::ProjectView* openPainting(const test::ScratchDir& dir, test::Studio& studio, float lightHeightPx = 60.0f) {
    lightpaint::SampleCaptureParams cp;
    cp.width = 160;
    cp.height = 90;
    cp.passFrames = 30;
    cp.heightPx = lightHeightPx;  // the light's distance from the wall: how far each light reaches
    EXPECT_TRUE(lightpaint::writeSampleCapture(cp, dir.file("capture.mkv")).ok());
    EXPECT_TRUE(saveDocument(dir.file("painting.json"), "lightpaint",
                             {{"capture", {{"videos", {{{"path", "capture.mkv"}}}},
                                           {"prepare", {{"color_space", "gamma2.2"}}}}}})
                    .ok());
    app::ProjectView* view = studio.window->openFile(QString::fromStdString(dir.file("painting.json")));
    EXPECT_NE(view, nullptr) << studio.errors.join("; ").toStdString();
    if (!view) return nullptr;
    test::settle(*studio.window, 120000);  // the capture is prepared once, into the project's cache
    test::settlePreview(view);
    return view;
}

}  // namespace tl
