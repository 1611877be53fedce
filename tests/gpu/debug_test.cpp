#include "gpu/debug.h"

#include <gtest/gtest.h>

#include "gpu/gl.h"
#include "gpu_fixture.h"

namespace tl::gpu {
namespace {

using test::GpuFixture;

TEST_F(GpuFixture, TheDebugCallbackCatchesADeliberateGlError) {
    glEnable(0xDEAD);  // GL_INVALID_ENUM
    std::vector<std::string> errors = context().debugLog().takeErrors();
    ASSERT_EQ(errors.size(), 1u);
    EXPECT_NE(errors[0].find("GL error"), std::string::npos) << errors[0];
    while (glGetError() != GL_NO_ERROR) {
    }
}

TEST_F(GpuFixture, CheckTurnsAGlErrorIntoAnInternalErrorNamingTheStep) {
    glBindBuffer(GL_SHADER_STORAGE_BUFFER, 4242);  // never generated: GL_INVALID_OPERATION
    Status s = checkGl("binding a stray buffer");
    ASSERT_FALSE(s);
    EXPECT_EQ(s.error().kind, ErrorKind::Internal);
    EXPECT_NE(s.error().message.find("binding a stray buffer"), std::string::npos) << s.error().message;
    EXPECT_TRUE(checkGl("nothing").ok());  // check clears what it reported
}

TEST_F(GpuFixture, CheckIsQuietWithoutErrors) {
    GLint v = 0;
    glGetIntegerv(GL_MAX_COMPUTE_SHADER_STORAGE_BLOCKS, &v);
    EXPECT_TRUE(checkGl("a harmless query").ok());
}

}  // namespace
}  // namespace tl::gpu
