#pragma once
// Limits every reader enforces before it allocates: a header that claims an absurd size is
// refused with a clear error instead of exhausting memory.
#include <cstdint>

namespace tl {

struct ReadLimits {
    std::uint64_t maxPixels = std::uint64_t(1) << 28;  // per image or frame (268 M pixels)
};

/// The process-wide default, changed by the command line or tests.
ReadLimits& defaultReadLimits();

}  // namespace tl
