#pragma once
// Inputs are read from regular files only. A device (/dev/zero), a FIFO or a socket has no end a
// reader can plan for: an image-format probe on /dev/zero never finishes, and a size limit that
// asks the file system for a size sees none. A path is checked (and a project read) through one
// open() whose result is fstat()ed, so what is checked is what is read; errors name the path and
// say what it is instead: no such file, a symbolic-link loop, a folder, a device or pipe.
#include <cstdint>
#include <string>

#include "core/error.h"

namespace tl {

/// Ok when `path` names a readable regular file (through symbolic links); otherwise a bad-input
/// error naming it.
Status checkRegularFile(const std::string& path);

/// The bytes of a regular file of at most maxBytes; `tooBig` ends the message when it is larger
/// (e.g. "a project file is under 64 MiB").
Expected<std::string> readRegularFile(const std::string& path, std::uint64_t maxBytes, const std::string& tooBig);

}  // namespace tl
