#include "fuzz/fuzz_support.h"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>

namespace tl::fuzz {

namespace fs = std::filesystem;

namespace {

const char* kindName(ErrorKind k) {
    switch (k) {
        case ErrorKind::BadInput: return "bad input";
        case ErrorKind::Usage: return "usage";
        case ErrorKind::Internal: return "internal";
        case ErrorKind::Cancelled: return "cancelled";
    }
    return "unknown";
}

[[noreturn]] void fail(const std::string& what) {
    std::fprintf(stderr, "fuzz: %s\n", what.c_str());
    std::abort();
}

/// The scratch folder, made on first use and removed when the process exits normally.
struct Scratch {
    fs::path dir;
    Scratch() {
        dir = fs::temp_directory_path() / ("timelight-fuzz-" + std::to_string(::getpid()));
        fs::create_directories(dir);
    }
    ~Scratch() {
        std::error_code ec;
        fs::remove_all(dir, ec);
    }
};

}  // namespace

void expect(bool condition, const std::string& what) {
    if (!condition) fail(what);
}

void expectClearError(const Error& e, const std::string& shown) {
    const std::string kind = kindName(e.kind);
    if (e.kind != ErrorKind::BadInput) fail("an error of kind " + kind + " (not bad input): " + e.message);
    if (e.message.empty()) fail("an empty error message");
    if (e.message.find('\n') != std::string::npos) fail("an error message of more than one line: " + e.message);
    if (e.message.find(quoted(shown)) == std::string::npos)
        fail("an error message that does not name " + quoted(shown) + ": " + e.message);
}

std::optional<LoadedDocument> projectFromBytes(const std::uint8_t* data, std::size_t size) {
    Expected<LoadedDocument> doc = parseDocument(std::string(reinterpret_cast<const char*>(data), size), kProjectName);
    if (!doc) {
        expectClearError(doc.error(), kProjectName);
        return std::nullopt;
    }
    return std::move(*doc);
}

std::string scratchFile(const std::string& name, const std::uint8_t* data, std::size_t size) {
    static Scratch scratch;
    const fs::path path = scratch.dir / name;
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
    out.close();
    if (!out) fail("cannot write the scratch file " + path.string());
    return path.string();
}

}  // namespace tl::fuzz
