#pragma once
// GL errors collected through KHR_debug (core since OpenGL 4.3). The callback is installed in
// every build type: a GL error in a pass is a bug (exit status 3), so it must not depend on a
// debug build to be seen. Messages of type ERROR and UNDEFINED_BEHAVIOR are kept; performance
// and other notes are dropped.
#include <mutex>
#include <string>
#include <string_view>
#include <vector>

#include "core/error.h"

namespace tl::gpu {

class DebugLog {
public:
    /// The errors since the last take, oldest first, and forget them.
    std::vector<std::string> takeErrors();
    bool hasErrors() const;

    /// Internal error naming `what` and the first GL error if any were reported (by the callback
    /// or, failing that, by glGetError) since the last check; clears them. Context must be current.
    Status check(std::string_view what);

    /// For the callback.
    void add(std::string message);

private:
    mutable std::mutex m_mutex;
    std::vector<std::string> m_errors;
};

}  // namespace tl::gpu
