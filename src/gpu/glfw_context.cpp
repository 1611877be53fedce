// The GLFW provider: a hidden window's context, for a desktop with a real GPU.
#include "gpu/gl.h"

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include <mutex>

#include "gpu/context.h"

namespace tl::gpu {

namespace {

// glfwInit/glfwTerminate are process-wide; count the windows that need GLFW alive.
std::mutex s_glfwMutex;
int s_glfwUsers = 0;
std::string s_lastGlfwError;

void onGlfwError(int /*code*/, const char* description) { s_lastGlfwError = description ? description : ""; }

std::string takeGlfwError() {
    std::string e = std::move(s_lastGlfwError);
    s_lastGlfwError.clear();
    return e.empty() ? "no reason given" : e;
}

void releaseGlfw() {
    std::lock_guard lock(s_glfwMutex);
    if (--s_glfwUsers == 0) glfwTerminate();
}

class GlfwContextImpl final : public Context {
public:
    explicit GlfwContextImpl(GLFWwindow* window) : Context("GLFW"), m_window(window) {}
    ~GlfwContextImpl() override {
        if (makeCurrent()) releaseResources();
        doneCurrent();
        glfwDestroyWindow(m_window);
        releaseGlfw();
    }
    ProcAddress getProcAddress(const char* name) const override { return glfwGetProcAddress(name); }
    Status init() {
        doMakeCurrent();
        return initialize();
    }

protected:
    bool doMakeCurrent() override {
        glfwMakeContextCurrent(m_window);
        return glfwGetCurrentContext() == m_window;
    }
    void doDoneCurrent() override { glfwMakeContextCurrent(nullptr); }

private:
    GLFWwindow* m_window;
};

}  // namespace

Expected<std::unique_ptr<Context>> createGlfwContext() {
    GLFWwindow* window = nullptr;
    {
        std::lock_guard lock(s_glfwMutex);
        glfwSetErrorCallback(onGlfwError);
        if (s_glfwUsers == 0 && !glfwInit())
            return Error::internal("GLFW could not start (" + takeGlfwError() + ")");
        ++s_glfwUsers;
        glfwDefaultWindowHints();
        glfwWindowHint(GLFW_VISIBLE, GLFW_FALSE);
        glfwWindowHint(GLFW_CLIENT_API, GLFW_OPENGL_API);
        glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, kRequiredGl.major);
        glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, kRequiredGl.minor);
        glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
        glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
        glfwWindowHint(GLFW_OPENGL_DEBUG_CONTEXT, GLFW_TRUE);
        window = glfwCreateWindow(16, 16, "timelight", nullptr, nullptr);
    }
    if (!window) {
        std::string reason = takeGlfwError();
        releaseGlfw();
        return Error::internal("GLFW could not open a hidden OpenGL 4.3 window (" + reason + ")");
    }
    auto context = std::make_unique<GlfwContextImpl>(window);
    if (Status s = context->init(); !s) return s.error();
    return std::unique_ptr<Context>(std::move(context));
}

}  // namespace tl::gpu
