#include "gpu/context.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>

#include "gpu/gl.h"
#include "gpu/select.h"
#include "gpu_fixture.h"

namespace tl::gpu {
namespace {

using test::GpuFixture;

TEST_F(GpuFixture, OSMesaGivesOpenGl43OrLaterOnASoftwareRenderer) {
    EXPECT_EQ(context().name(), "OSMesa");
    EXPECT_TRUE(context().version().atLeast(4, 3)) << context().describe();
    EXPECT_TRUE(context().isSoftware()) << context().renderer();
    EXPECT_FALSE(context().renderer().empty());
    EXPECT_NE(context().describe().find("OpenGL 4."), std::string::npos) << context().describe();
    EXPECT_EQ(Context::current(), &context());
    GLint groups = 0;
    glGetIntegeri_v(GL_MAX_COMPUTE_WORK_GROUP_COUNT, 0, &groups);
    EXPECT_GT(groups, 0);
}

TEST_F(GpuFixture, ASecondOSMesaContextCoexistsAndTheLoaderFollowsTheCurrentOne) {
    auto second = createOSMesaContext();
    ASSERT_TRUE(second) << second.error().message;
    EXPECT_EQ(Context::current(), second->get());
    EXPECT_NE(glGetString(GL_RENDERER), nullptr);
    second->reset();
    ASSERT_TRUE(context().makeCurrent());
    EXPECT_NE(glGetString(GL_RENDERER), nullptr);
}

TEST(GpuChoice, ParsesAndNamesTheThreeChoices) {
    for (GpuChoice c : {GpuChoice::Auto, GpuChoice::OSMesa, GpuChoice::None}) {
        auto parsed = parseGpuChoice(gpuChoiceName(c));
        ASSERT_TRUE(parsed);
        EXPECT_EQ(*parsed, c);
    }
    auto bad = parseGpuChoice("cuda");
    ASSERT_FALSE(bad);
    EXPECT_EQ(bad.error().kind, ErrorKind::Usage);
    EXPECT_NE(bad.error().message.find("\"cuda\""), std::string::npos) << bad.error().message;
}

TEST(GpuChoice, NoneGivesNoContextAndSaysNothing) {
    ::testing::internal::CaptureStderr();
    auto c = acquire(GpuChoice::None);
    const std::string said = ::testing::internal::GetCapturedStderr();
    ASSERT_TRUE(c);
    EXPECT_EQ(*c, nullptr);
    EXPECT_EQ(said, "");
}

bool hasDisplay() {
    for (const char* v : {"DISPLAY", "WAYLAND_DISPLAY"})
        if (const char* s = std::getenv(v); s && *s) return true;
    return false;
}

TEST(GpuChoice, AutoPicksARealGpuOrFallsBackToTheCpuSayingSoOnce) {
    ::testing::internal::CaptureStderr();
    auto first = acquire(GpuChoice::Auto);
    auto second = acquire(GpuChoice::Auto);
    const std::string said = ::testing::internal::GetCapturedStderr();
    ASSERT_TRUE(first);
    ASSERT_TRUE(second);
    EXPECT_EQ(*first, *second);
    if (*first) {
        EXPECT_FALSE((*first)->isSoftware()) << (*first)->describe();
        EXPECT_EQ(said, "");
    } else {
        std::printf("  auto fell back: %s", said.c_str());
        const std::string line = "timelight: no OpenGL 4.3 context (";
        EXPECT_EQ(said.find(line), 0u) << said;
        EXPECT_EQ(said.find(line, 1), std::string::npos) << "said twice: " << said;
        EXPECT_NE(said.find("); rendering on the CPU.\n"), std::string::npos) << said;
    }
    // Leave the OSMesa context current for the tests that follow.
    auto osmesa = acquire(GpuChoice::OSMesa, false);
    if (osmesa) (*osmesa)->makeCurrent();
}

TEST(GlfwContext, FailsCleanlyWithoutADisplay) {
    if (hasDisplay()) GTEST_SKIP() << "a display is available";
    auto c = createGlfwContext();
    ASSERT_FALSE(c);
    EXPECT_NE(c.error().message.find("GLFW"), std::string::npos) << c.error().message;
    auto osmesa = acquire(GpuChoice::OSMesa, false);
    if (osmesa) (*osmesa)->makeCurrent();
}

}  // namespace
}  // namespace tl::gpu
