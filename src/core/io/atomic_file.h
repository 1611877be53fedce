#pragma once
// Atomic file replacement: write to a temporary file beside the target, fsync it, rename it over
// the target, fsync the folder. A crash or Ctrl+C leaves either the old file or the new one,
// never half of one. The temporary name keeps the target's extension last (".name.tmp-PID-N.png")
// so writers that choose a format by extension choose the right one.
#include <cstdio>
#include <string>
#include <string_view>

#include "core/error.h"

namespace tl {

/// A fresh temporary path in the same folder as `target`.
std::string temporaryPathFor(const std::string& target);

/// fsync `tmp`, rename it to `target`, fsync the folder. On failure `tmp` is removed.
Status commitTemporary(const std::string& tmp, const std::string& target);

/// Write `bytes` to `target` atomically: every write, the fsync and the close are checked, and on
/// any failure (a full disk) the temporary is removed and `target` is untouched.
Status writeFileAtomically(const std::string& target, std::string_view bytes);

/// Flush, fsync and close a stdio file written inside a folder that is renamed into place later
/// (a cache entry, a capture bundle); false when any of them failed (a full disk).
bool closeSynced(std::FILE* f);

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
