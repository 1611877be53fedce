#include "gpu/context.h"

#include <algorithm>
#include <cctype>

#include "gpu/gl.h"

namespace tl::gpu {

namespace {

thread_local Context* t_current = nullptr;
// glad's function pointers are process-wide: the context they were last loaded for.
const Context* s_loadedFor = nullptr;

GLADapiproc loadThrough(void* context, const char* name) {
    return reinterpret_cast<GLADapiproc>(static_cast<const Context*>(context)->getProcAddress(name));
}

const char* debugTypeName(GLenum type) {
    switch (type) {
        case GL_DEBUG_TYPE_ERROR: return "error";
        case GL_DEBUG_TYPE_UNDEFINED_BEHAVIOR: return "undefined behaviour";
        default: return "message";
    }
}

void GLAD_API_PTR onDebugMessage(GLenum source, GLenum type, GLuint id, GLenum /*severity*/,
                                 GLsizei length, const GLchar* message, const void* log) {
    if (type != GL_DEBUG_TYPE_ERROR && type != GL_DEBUG_TYPE_UNDEFINED_BEHAVIOR) return;
    // A shader that does not compile is an error of its ComputeProgram, log included.
    if (source == GL_DEBUG_SOURCE_SHADER_COMPILER) return;
    std::string text = length >= 0 ? std::string(message, static_cast<std::size_t>(length)) : std::string(message);
    while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
    const_cast<DebugLog*>(static_cast<const DebugLog*>(log))
        ->add(std::string("GL ") + debugTypeName(type) + " " + std::to_string(id) + ": " + text);
}

std::string glString(GLenum which) {
    const GLubyte* s = glGetString(which);
    return s ? reinterpret_cast<const char*>(s) : "";
}

bool looksSoftware(std::string renderer) {
    std::transform(renderer.begin(), renderer.end(), renderer.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    for (const char* s : {"llvmpipe", "softpipe", "swrast", "lavapipe", "software rasterizer"})
        if (renderer.find(s) != std::string::npos) return true;
    return false;
}

const char* glErrorName(GLenum e) {
    switch (e) {
        case GL_INVALID_ENUM: return "GL_INVALID_ENUM";
        case GL_INVALID_VALUE: return "GL_INVALID_VALUE";
        case GL_INVALID_OPERATION: return "GL_INVALID_OPERATION";
        case GL_INVALID_FRAMEBUFFER_OPERATION: return "GL_INVALID_FRAMEBUFFER_OPERATION";
        case GL_OUT_OF_MEMORY: return "GL_OUT_OF_MEMORY";
        default: return "GL error";
    }
}

}  // namespace

// ---- DebugLog ----------------------------------------------------------------------------

std::vector<std::string> DebugLog::takeErrors() {
    std::lock_guard lock(m_mutex);
    return std::exchange(m_errors, {});
}

bool DebugLog::hasErrors() const {
    std::lock_guard lock(m_mutex);
    return !m_errors.empty();
}

void DebugLog::add(std::string message) {
    std::lock_guard lock(m_mutex);
    m_errors.push_back(std::move(message));
}

Status DebugLog::check(std::string_view what) {
    // glGetError as well: the flag is set whether or not the callback saw it, and a context
    // whose driver reports nothing through KHR_debug still fails here.
    std::vector<std::string> flags;
    for (GLenum e = glGetError(); e != GL_NO_ERROR; e = glGetError()) flags.push_back(glErrorName(e));
    std::vector<std::string> errors = takeErrors();
    if (errors.empty()) errors = std::move(flags);
    if (errors.empty()) return {};
    std::string m = std::string(what) + " raised " + errors.front();
    if (errors.size() > 1) m += " (and " + std::to_string(errors.size() - 1) + " more)";
    return Error::internal(m + ".");
}

Status checkGl(std::string_view what) {
    Context* c = Context::current();
    if (!c) return Error::internal(std::string(what) + ": no OpenGL context is current.");
    return c->debugLog().check(what);
}

// ---- Context -----------------------------------------------------------------------------

Context::Context(std::string providerName) : m_name(std::move(providerName)) {}

Context::~Context() {
    if (t_current == this) t_current = nullptr;
    if (s_loadedFor == this) s_loadedFor = nullptr;
}

Context* Context::current() { return t_current; }

bool Context::makeCurrent() {
    if (!doMakeCurrent()) return false;
    if (s_loadedFor != this) {
        if (!gladLoadGLUserPtr(loadThrough, this)) {
            doDoneCurrent();
            return false;
        }
        s_loadedFor = this;
    }
    t_current = this;
    return true;
}

void Context::doneCurrent() {
    doDoneCurrent();
    if (t_current == this) t_current = nullptr;
}

std::string Context::describe() const {
    return m_name + ": " + m_renderer + ", OpenGL " + std::to_string(m_version.major) + "." +
           std::to_string(m_version.minor);
}

Status Context::initialize() {
    t_current = this;
    s_loadedFor = nullptr;
    if (!gladLoadGLUserPtr(loadThrough, this))
        return Error::internal(m_name + " gave no OpenGL functions (glGetString is missing).");
    s_loadedFor = this;
    m_renderer = glString(GL_RENDERER);
    m_vendor = glString(GL_VENDOR);
    m_versionString = glString(GL_VERSION);
    glGetIntegerv(GL_MAJOR_VERSION, &m_version.major);
    glGetIntegerv(GL_MINOR_VERSION, &m_version.minor);
    m_software = looksSoftware(m_renderer);
    if (!m_version.atLeast(kRequiredGl.major, kRequiredGl.minor) || !glDispatchCompute ||
        !glDebugMessageCallback)
        return Error::internal(m_name + " gives OpenGL " + std::to_string(m_version.major) + "." +
                               std::to_string(m_version.minor) + " (" + m_renderer +
                               "); compute needs 4.3");

    glEnable(GL_DEBUG_OUTPUT);
    glEnable(GL_DEBUG_OUTPUT_SYNCHRONOUS);
    glDebugMessageCallback(onDebugMessage, &m_debug);
    glDebugMessageControl(GL_DONT_CARE, GL_DONT_CARE, GL_DONT_CARE, 0, nullptr, GL_TRUE);
    return m_debug.check(m_name + " context set-up");
}

void Context::releaseResources() { m_cache.clear(); }

}  // namespace tl::gpu
