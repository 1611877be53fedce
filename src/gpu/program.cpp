#include "gpu/program.h"

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <utility>

#include "core/install_layout.h"
#include "gpu/gl.h"

namespace tl::gpu {

namespace {

Expected<std::string> readText(const std::string& relPath) {
    const std::string full = shaderDir() + "/" + relPath;
    std::ifstream f(full, std::ios::binary);
    if (!f)
        return Error::internal(quoted(full) +
                               " is missing; set TL_SHADER_DIR to the folder of timelight's shaders.");
    std::ostringstream s;
    s << f.rdbuf();
    return s.str();
}

bool startsWith(std::string_view line, std::string_view prefix) {
    const auto first = line.find_first_not_of(" \t");
    return first != std::string_view::npos && line.substr(first).starts_with(prefix);
}

struct Expander {
    ShaderSource out;
    std::set<std::string> seen;
    const std::vector<std::string>* defines = nullptr;

    // Appends file `path` to out.text; `top` is the file with the #version line.
    Status expand(const std::string& path, bool top, const std::string& includedFrom) {
        if (!seen.insert(path).second) return {};  // each file once, like #pragma once
        auto text = readText(path);
        if (!text) {
            if (includedFrom.empty()) return text.error();
            return Error::internal(quoted(shaderDir() + "/" + includedFrom) + " includes " + quoted(path) +
                                   ", which is missing.");
        }
        const int index = static_cast<int>(out.files.size());
        out.files.push_back(path);
        if (!top) out.text += "#line 1 " + std::to_string(index) + "\n";

        static const std::regex include(R"re(^\s*#\s*include\s+"([^"]+)"\s*$)re");
        std::istringstream in(*text);
        std::string line;
        int number = 0;
        bool sawVersion = false;
        while (std::getline(in, line)) {
            ++number;
            if (!line.empty() && line.back() == '\r') line.pop_back();
            std::smatch m;
            if (std::regex_match(line, m, include)) {
                if (Status s = expand(m[1].str(), false, path); !s) return s;
                out.text += "#line " + std::to_string(number + 1) + " " + std::to_string(index) + "\n";
                continue;
            }
            out.text += line + "\n";
            if (top && !sawVersion && startsWith(line, "#version")) {
                sawVersion = true;
                for (const std::string& d : *defines) out.text += "#define " + d + "\n";
                out.text += "#line " + std::to_string(number + 1) + " " + std::to_string(index) + "\n";
            }
        }
        if (top && !sawVersion)
            return Error::internal(quoted(shaderDir() + "/" + path) + " has no #version line.");
        return {};
    }
};

// Compilers name sources by number: Mesa "0:12(5): error: ...", NVIDIA "0(12) : error C...".
std::string withFileNames(const std::string& log, const std::vector<std::string>& files) {
    static const std::regex mesa(R"(^(\d+):(\d+)\((\d+)\))");
    static const std::regex nvidia(R"(^(\d+)\((\d+)\))");
    std::istringstream in(log);
    std::string line, out;
    auto fileOf = [&](const std::string& n) {
        const std::size_t i = std::stoul(n);
        return i < files.size() ? files[i] : n;
    };
    while (std::getline(in, line)) {
        std::smatch m;
        if (std::regex_search(line, m, mesa))
            line = fileOf(m[1].str()) + ":" + m[2].str() + ":" + m[3].str() + m.suffix().str();
        else if (std::regex_search(line, m, nvidia))
            line = fileOf(m[1].str()) + ":" + m[2].str() + m.suffix().str();
        if (!out.empty()) out += "\n";
        out += line;
    }
    return out;
}

std::string shaderLog(GLuint shader) {
    GLint length = 0;
    glGetShaderiv(shader, GL_INFO_LOG_LENGTH, &length);
    std::string log(static_cast<std::size_t>(std::max(length, 1)), '\0');
    glGetShaderInfoLog(shader, length, nullptr, log.data());
    log.resize(std::strlen(log.c_str()));
    return log;
}

std::string programLog(GLuint program) {
    GLint length = 0;
    glGetProgramiv(program, GL_INFO_LOG_LENGTH, &length);
    std::string log(static_cast<std::size_t>(std::max(length, 1)), '\0');
    glGetProgramInfoLog(program, length, nullptr, log.data());
    log.resize(std::strlen(log.c_str()));
    return log;
}

}  // namespace

std::string shaderDir() {
    if (const char* env = std::getenv("TL_SHADER_DIR"); env && *env) return env;
    if (std::string installed = installedDataDir("shaders"); !installed.empty()) return installed;
    return TL_SHADER_DIR;
}

Expected<ShaderSource> loadShaderSource(const std::string& path, const std::vector<std::string>& defines) {
    Expander e;
    e.defines = &defines;
    if (Status s = e.expand(path, true, ""); !s) return s.error();
    return std::move(e.out);
}

ComputeProgram::~ComputeProgram() { reset(); }
ComputeProgram::ComputeProgram(ComputeProgram&& o) noexcept
    : m_name(std::exchange(o.m_name, 0)), m_localSize(o.m_localSize), m_displayName(std::move(o.m_displayName)) {}
ComputeProgram& ComputeProgram::operator=(ComputeProgram&& o) noexcept {
    if (this != &o) {
        reset();
        m_name = std::exchange(o.m_name, 0);
        m_localSize = o.m_localSize;
        m_displayName = std::move(o.m_displayName);
    }
    return *this;
}

void ComputeProgram::reset() {
    if (m_name) glDeleteProgram(m_name);
    m_name = 0;
}

Expected<ComputeProgram> ComputeProgram::load(const std::string& path, const std::vector<std::string>& defines) {
    auto source = loadShaderSource(path, defines);
    if (!source) return source.error();
    return compile(*source, path);
}

Expected<ComputeProgram> ComputeProgram::compile(const ShaderSource& source, const std::string& displayName) {
    GLuint shader = glCreateShader(GL_COMPUTE_SHADER);
    const char* text = source.text.c_str();
    glShaderSource(shader, 1, &text, nullptr);
    glCompileShader(shader);
    GLint ok = GL_FALSE;
    glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
    if (!ok) {
        std::string log = withFileNames(shaderLog(shader), source.files);
        glDeleteShader(shader);
        return Error::internal(quoted(displayName) + " does not compile:\n" + log);
    }
    ComputeProgram p;
    p.m_displayName = displayName;
    p.m_name = glCreateProgram();
    glAttachShader(p.m_name, shader);
    glLinkProgram(p.m_name);
    glDeleteShader(shader);
    glGetProgramiv(p.m_name, GL_LINK_STATUS, &ok);
    if (!ok) return Error::internal(quoted(displayName) + " does not link:\n" + withFileNames(programLog(p.m_name), source.files));
    glGetProgramiv(p.m_name, GL_COMPUTE_WORK_GROUP_SIZE, p.m_localSize.data());
    if (Status s = checkGl("building " + quoted(displayName)); !s) return s.error();
    return p;
}

void ComputeProgram::use() const { glUseProgram(m_name); }

void ComputeProgram::set(const char* uniform, int v) const {
    glProgramUniform1i(m_name, glGetUniformLocation(m_name, uniform), v);
}
void ComputeProgram::set(const char* uniform, float v) const {
    glProgramUniform1f(m_name, glGetUniformLocation(m_name, uniform), v);
}
void ComputeProgram::set(const char* uniform, int x, int y) const {
    glProgramUniform2i(m_name, glGetUniformLocation(m_name, uniform), x, y);
}
void ComputeProgram::set(const char* uniform, float x, float y) const {
    glProgramUniform2f(m_name, glGetUniformLocation(m_name, uniform), x, y);
}

void ComputeProgram::dispatch(int groupsX, int groupsY, int groupsZ) const {
    use();
    if (groupsX > 0 && groupsY > 0 && groupsZ > 0)
        glDispatchCompute(static_cast<GLuint>(groupsX), static_cast<GLuint>(groupsY), static_cast<GLuint>(groupsZ));
}

void ComputeProgram::dispatchCovering(int width, int height, int depth) const {
    dispatch(groupCount(width, m_localSize[0]), groupCount(height, m_localSize[1]), groupCount(depth, m_localSize[2]));
}

void memoryBarrier(Barrier what) {
    const unsigned w = static_cast<unsigned>(what);
    if (w == static_cast<unsigned>(Barrier::All)) {
        glMemoryBarrier(GL_ALL_BARRIER_BITS);
        return;
    }
    GLbitfield bits = 0;
    if (w & static_cast<unsigned>(Barrier::ImageAccess)) bits |= GL_SHADER_IMAGE_ACCESS_BARRIER_BIT;
    if (w & static_cast<unsigned>(Barrier::TextureFetch)) bits |= GL_TEXTURE_FETCH_BARRIER_BIT;
    if (w & static_cast<unsigned>(Barrier::ShaderStorage)) bits |= GL_SHADER_STORAGE_BARRIER_BIT;
    if (w & static_cast<unsigned>(Barrier::TextureUpdate)) bits |= GL_TEXTURE_UPDATE_BARRIER_BIT;
    if (w & static_cast<unsigned>(Barrier::BufferUpdate)) bits |= GL_BUFFER_UPDATE_BARRIER_BIT;
    glMemoryBarrier(bits);
}

void finish() { glFinish(); }

}  // namespace tl::gpu
