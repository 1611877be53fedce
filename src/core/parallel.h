#pragma once
// One threading mechanism project-wide: OpenCV's parallel_for_ (its pool also serves OpenCV's
// own kernels, so --threads N sets one pool). Work is split by rows: results never depend on the
// thread count.
#include <functional>

namespace tl {

/// Run body(begin, end) over [0, count) in parallel chunks.
void parallelFor(int count, const std::function<void(int begin, int end)>& body);

/// Set the worker count for timelight, OpenCV and OpenImageIO (0 = all cores).
void setThreadCount(int threads);
int threadCount();

}  // namespace tl
