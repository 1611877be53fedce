#pragma once
// The fixture of timelight's GPU tests: the process's OSMesa context, current; a test skips only
// when no OpenGL 4.3 context can be made (and says why). Every GL error the KHR_debug callback
// collected during a test is a failure.
#include <gtest/gtest.h>

#include "gpu/context.h"
#include "gpu/select.h"

namespace tl::gpu::test {

class GpuFixture : public ::testing::Test {
protected:
    void SetUp() override {
        auto c = acquire(GpuChoice::OSMesa, false);
        if (!c) GTEST_SKIP() << "no OpenGL 4.3 context: " << c.error().message;
        m_context = *c;
        m_context->debugLog().takeErrors();
    }
    void TearDown() override {
        if (!m_context) return;
        for (const std::string& e : m_context->debugLog().takeErrors()) ADD_FAILURE() << e;
    }
    Context& context() { return *m_context; }

    Context* m_context = nullptr;
};

}  // namespace tl::gpu::test
