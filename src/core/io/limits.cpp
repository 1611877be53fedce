#include "core/io/limits.h"

namespace tl {

ReadLimits& defaultReadLimits() {
    static ReadLimits limits;
    return limits;
}

}  // namespace tl
