#pragma once
// The error of a still whose header is damaged, found before a decoder allocates what the header
// claims: a part of the file (a PNG chunk, an EXR attribute) announces its size, and a decoder
// allocates that much before it finds the file short (found by the image_reader fuzz target:
// files of 1 KB claiming 1.7 and 2 GB).
#include <string>

#include "core/error.h"

namespace tl {

/// `"x.png": the header is damaged (DETAIL).`, with the detail (a decoder's words, a chunk's
/// name) made printable and short whatever bytes it holds.
Error damagedHeader(const std::string& path, std::string detail);

}  // namespace tl
