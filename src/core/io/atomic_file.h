#pragma once
// Atomic file replacement: write to a temporary file beside the target, fsync it, rename it over
// the target, fsync the folder. A crash or Ctrl+C leaves either the old file or the new one,
// never half of one. The temporary name keeps the target's extension last (".name.tmp-PID-N.png")
// so writers that choose a format by extension choose the right one.
#include <string>

#include "core/error.h"

namespace tl {

/// A fresh temporary path in the same folder as `target`.
std::string temporaryPathFor(const std::string& target);

/// fsync `tmp`, rename it to `target`, fsync the folder. On failure `tmp` is removed.
Status commitTemporary(const std::string& tmp, const std::string& target);

/// Write `bytes` to `target` atomically.
Status writeFileAtomically(const std::string& target, const std::string& bytes);

/// Removes a temporary file on destruction unless release()d: for early returns and exceptions.
class TemporaryFileGuard {
public:
    explicit TemporaryFileGuard(std::string path) : m_path(std::move(path)) {}
    ~TemporaryFileGuard();
    TemporaryFileGuard(const TemporaryFileGuard&) = delete;
    TemporaryFileGuard& operator=(const TemporaryFileGuard&) = delete;
    const std::string& path() const { return m_path; }
    void release() { m_path.clear(); }

private:
    std::string m_path;
};

}  // namespace tl
