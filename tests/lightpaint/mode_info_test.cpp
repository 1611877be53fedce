// What the light-painting mode tells editors about a document: a painting without animation
// renders one still, one with an animation a clip.
#include <gtest/gtest.h>

#include "core/document/document.h"
#include "core/document/mode_registry.h"

namespace tl {
namespace {

TEST(LightpaintModeInfo, APaintingRendersAStillAndAnAnimationAClip) {
    const ModeInfo* mode = findMode("lightpaint");
    ASSERT_NE(mode, nullptr);
    ASSERT_TRUE(mode->stillOutput);
    auto still = parseDocument(R"({"timelight": 1, "mode": "lightpaint", "capture": {"videos": [{"path": "c.mkv"}]}})", "p.json");
    ASSERT_TRUE(still.ok());
    EXPECT_TRUE(mode->stillOutput(*still));
    auto animated = parseDocument(
        R"({"timelight": 1, "mode": "lightpaint", "capture": {"videos": [{"path": "c.mkv"}]}, "animation": {"stroke": "s"}})", "p.json");
    ASSERT_TRUE(animated.ok());
    EXPECT_FALSE(mode->stillOutput(*animated));
}

}  // namespace
}  // namespace tl
