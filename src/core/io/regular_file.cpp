#include "core/io/regular_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace tl {

namespace {

Error openError(const std::string& path, int e) {
    switch (e) {
        case ENOENT: return Error::badInput(quoted(path) + ": no such file.");
        case ENOTDIR: return Error::badInput(quoted(path) + ": no such file (a part of the path is not a folder).");
        case ELOOP: return Error::badInput(quoted(path) + ": is a symbolic link that leads back to itself (a loop).");
        case EACCES: return Error::badInput(quoted(path) + ": cannot be read (permission denied).");
        case ENAMETOOLONG: return Error::badInput(quoted(path) + ": the path is too long.");
        default: return Error::badInput(quoted(path) + ": cannot be opened (" + std::strerror(e) + ").");
    }
}

Status checkMode(const std::string& path, mode_t mode) {
    if (S_ISREG(mode)) return {};
    if (S_ISDIR(mode)) return Error::badInput(quoted(path) + ": is a folder, not a file.");
    return Error::badInput(quoted(path) + ": is not a regular file (a device, pipe or socket); timelight reads its inputs from files.");
}

/// open() that neither blocks on a FIFO nor follows anything but the path's own links.
int openForReading(const std::string& path) { return ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY); }

}  // namespace

Status checkRegularFile(const std::string& path) {
    if (path.empty()) return Error::badInput("an input path is empty.");
    struct stat st {};
    // stat first: it names a missing file or a loop without opening anything (a device's open
    // may have effects).
    if (::stat(path.c_str(), &st) != 0) return openError(path, errno);
    if (Status s = checkMode(path, st.st_mode); !s) return s;
    int fd = openForReading(path);
    if (fd < 0) return openError(path, errno);
    ::close(fd);
    return {};
}

Expected<std::string> readRegularFile(const std::string& path, std::uint64_t maxBytes, const std::string& tooBig) {
    if (path.empty()) return Error::badInput("an input path is empty.");
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0) return openError(path, errno);
    if (Status s = checkMode(path, st.st_mode); !s) return s.error();
    int fd = openForReading(path);
    if (fd < 0) return openError(path, errno);
    struct Closer {
        int fd;
        ~Closer() { ::close(fd); }
    } closer{fd};
    if (::fstat(fd, &st) != 0) return openError(path, errno);
    if (Status s = checkMode(path, st.st_mode); !s) return s.error();  // replaced between stat and open
    if (static_cast<std::uint64_t>(st.st_size) > maxBytes)
        return Error::badInput(quoted(path) + ": is " + std::to_string(static_cast<std::uint64_t>(st.st_size) >> 20) +
                               " MiB; " + tooBig + ".");
    std::string bytes;
    bytes.reserve(static_cast<std::size_t>(st.st_size));
    char buf[1 << 16];
    for (;;) {
        ssize_t n = ::read(fd, buf, sizeof buf);
        if (n < 0 && errno == EINTR) continue;
        if (n < 0) return Error::badInput(quoted(path) + ": could not be read (" + std::strerror(errno) + ").");
        if (n == 0) break;
        bytes.append(buf, static_cast<std::size_t>(n));
        // A file that grows while it is read is held to the same limit.
        if (bytes.size() > maxBytes)
            return Error::badInput(quoted(path) + ": is over " + std::to_string(maxBytes >> 20) + " MiB; " + tooBig + ".");
    }
    return bytes;
}

}  // namespace tl
