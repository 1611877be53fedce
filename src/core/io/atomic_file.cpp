#include "core/io/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

namespace tl {

namespace fs = std::filesystem;

std::string temporaryPathFor(const std::string& target) {
    static std::atomic<int> counter{0};
    fs::path p(target);
    std::string stem = p.stem().string(), ext = p.extension().string();
    std::string name = "." + stem + ".tmp-" + std::to_string(getpid()) + "-" + std::to_string(counter++) + ext;
    return (p.parent_path() / name).string();
}

namespace {
bool fsyncPath(const std::string& path, bool directory) {
    int fd = ::open(path.c_str(), directory ? (O_RDONLY | O_DIRECTORY) : O_RDONLY);
    if (fd < 0) return false;
    bool ok = ::fsync(fd) == 0 || directory;  // some file systems refuse fsync on folders
    ::close(fd);
    return ok;
}
}  // namespace

Status commitTemporary(const std::string& tmp, const std::string& target) {
    if (!fsyncPath(tmp, false)) {
        int e = errno;
        std::remove(tmp.c_str());
        return Error::badInput(quoted(target) + ": could not write (" + std::strerror(e) + ").");
    }
    if (std::rename(tmp.c_str(), target.c_str()) != 0) {
        int e = errno;
        std::remove(tmp.c_str());
        return Error::badInput(quoted(target) + ": could not replace the file (" + std::strerror(e) + ").");
    }
    fs::path dir = fs::path(target).parent_path();
    fsyncPath(dir.empty() ? "." : dir.string(), true);
    return {};
}

Status writeFileAtomically(const std::string& target, const std::string_view bytes) {
    std::string tmp = temporaryPathFor(target);
    TemporaryFileGuard guard(tmp);
    int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd < 0) return Error::badInput(quoted(target) + ": could not create a file there (" + std::strerror(errno) + ").");
    // Every write, the fsync and the close are checked: a full disk shows in any of them (NFS
    // and some FUSE file systems report it only at close).
    auto failed = [&](int e) {
        ::close(fd);
        return Error::badInput(quoted(target) + ": could not write (" + std::strerror(e) + ").");
    };
    std::size_t done = 0;
    while (done < bytes.size()) {
        ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
        if (n < 0 && errno == EINTR) continue;
        if (n < 0) return failed(errno);
        if (n == 0) return failed(ENOSPC);
        done += static_cast<std::size_t>(n);
    }
    if (::fsync(fd) != 0) return failed(errno);
    if (::close(fd) != 0) return Error::badInput(quoted(target) + ": could not write (" + std::strerror(errno) + ").");
    guard.release();
    return commitTemporary(tmp, target);
}

bool closeSynced(std::FILE* f) {
    bool ok = std::fflush(f) == 0;
    ok = ::fsync(::fileno(f)) == 0 && ok;
    return std::fclose(f) == 0 && ok;
}

TemporaryFileGuard::~TemporaryFileGuard() {
    if (!m_path.empty()) std::remove(m_path.c_str());
}

}  // namespace tl
