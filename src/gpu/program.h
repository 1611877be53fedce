#pragma once
// Compute programs loaded from files under shaders/ (never GLSL assembled from C++ strings).
// The folder is $TL_SHADER_DIR, else an installed tree's share/timelight/shaders
// (core/install_layout.h), else the build's. A line `#include "common/x.glsl"` is replaced by
// that file (path relative to the shader folder, each file once), with #line directives so that
// the compiler's messages, which name sources by number, are translated back to file names in the error.
#include <array>
#include <string>
#include <vector>

#include "core/error.h"

namespace tl::gpu {

/// The shader folder in use (environment first, then the installed tree's, then the build's).
std::string shaderDir();

struct ShaderSource {
    std::string text;                 // ready for glShaderSource
    std::vector<std::string> files;   // files[i] is source-string number i of the #line directives
};

/// Read `path` (relative to shaderDir(), e.g. "core/weighted_sum.comp"), resolve its includes
/// and put `defines` ("NAME" or "NAME VALUE") right after its #version line.
Expected<ShaderSource> loadShaderSource(const std::string& path, const std::vector<std::string>& defines = {});

class ComputeProgram {
public:
    ComputeProgram() = default;
    ~ComputeProgram();
    ComputeProgram(ComputeProgram&& o) noexcept;
    ComputeProgram& operator=(ComputeProgram&& o) noexcept;
    ComputeProgram(const ComputeProgram&) = delete;
    ComputeProgram& operator=(const ComputeProgram&) = delete;

    /// Load, compile and link shaders/<path>; the error names the file and holds the compiler's
    /// log (source numbers turned into file names).
    static Expected<ComputeProgram> load(const std::string& path, const std::vector<std::string>& defines = {});
    /// Compile prepared source; `displayName` names it in errors.
    static Expected<ComputeProgram> compile(const ShaderSource& source, const std::string& displayName);

    void use() const;
    /// Uniforms by name, on this program (it need not be in use); unknown names are ignored, as
    /// GL does for uniforms the compiler optimized away.
    void set(const char* uniform, int v) const;
    void set(const char* uniform, float v) const;
    void set(const char* uniform, int x, int y) const;
    void set(const char* uniform, float x, float y) const;

    /// gl_WorkGroupSize as linked.
    std::array<int, 3> localSize() const { return m_localSize; }
    /// Use the program and run groupsX × groupsY × groupsZ work groups.
    void dispatch(int groupsX, int groupsY = 1, int groupsZ = 1) const;
    /// Use the program and cover width × height × depth invocations (rounded up to whole groups);
    /// shaders test their bounds.
    void dispatchCovering(int width, int height = 1, int depth = 1) const;

    const std::string& displayName() const { return m_displayName; }
    explicit operator bool() const { return m_name != 0; }
    unsigned name() const { return m_name; }

private:
    void reset();
    unsigned m_name = 0;
    std::array<int, 3> m_localSize{1, 1, 1};
    std::string m_displayName;
};

/// Work groups needed to cover n invocations with groups of `local`.
constexpr int groupCount(int n, int local) { return n <= 0 ? 0 : (n + local - 1) / local; }

/// What a later command reads that a shader wrote (glMemoryBarrier bits).
enum class Barrier : unsigned {
    ImageAccess = 1u << 0,    // imageLoad/imageStore in a later dispatch
    TextureFetch = 1u << 1,   // texelFetch/texture in a later dispatch
    ShaderStorage = 1u << 2,  // SSBO reads in a later dispatch
    TextureUpdate = 1u << 3,  // glGetTexImage / glTexSubImage (Texture::download/upload)
    BufferUpdate = 1u << 4,   // glGetBufferSubData / glBufferSubData (Buffer::download/upload)
    All = 0xffffffffu,
};
constexpr Barrier operator|(Barrier a, Barrier b) {
    return static_cast<Barrier>(static_cast<unsigned>(a) | static_cast<unsigned>(b));
}
void memoryBarrier(Barrier what);

/// Wait for the GPU to finish (for timing and before reading host-visible results).
void finish();

}  // namespace tl::gpu
