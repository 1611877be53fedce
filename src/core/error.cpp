#include "core/error.h"

namespace tl {

int exitStatus(ErrorKind kind) {
    switch (kind) {
        case ErrorKind::BadInput: return 1;
        case ErrorKind::Usage: return 2;
        case ErrorKind::Internal: return 3;
        case ErrorKind::Cancelled: return 130;
    }
    return 3;
}

std::string quoted(const std::string& path) { return "\"" + path + "\""; }

}  // namespace tl
