#pragma once
// The check the still readers make before a decoder allocates what a header claims: a part of
// the file (a PNG chunk, an EXR attribute) announces its size, and the decoder allocates that
// much before it finds the file short. A part claiming more bytes than the file holds after it
// is refused first (found by the image_reader fuzz target: 1 KB files claiming 1.7 and 2 GB).
#include <cstdint>
#include <string>

#include "core/error.h"

namespace tl {

/// The error for a part claiming more than the file holds: `"x.png": the header is damaged (its
/// chunk "tEXt" claims 2019771763 bytes; the file has 300 more).` `kind` names the part
/// ("chunk", "attribute"); `name` is quoted printable and short, whatever bytes it holds.
Error claimsMoreThanTheFile(const std::string& path, const std::string& kind, std::string name, std::int64_t claimed,
                            std::int64_t remaining);

}  // namespace tl
