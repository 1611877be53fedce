#include "core/parallel.h"

#include <opencv2/core.hpp>

#include <thread>

#include "core/io/exr_io.h"
#include "core/io/oiio_api.h"

namespace tl {

void parallelFor(int count, const std::function<void(int, int)>& body) {
    if (count <= 0) return;
    cv::parallel_for_(cv::Range(0, count), [&](const cv::Range& r) { body(r.start, r.end); });
}

void setThreadCount(int threads) {
    int n = threads > 0 ? threads : static_cast<int>(std::thread::hardware_concurrency());
    cv::setNumThreads(n);
    setOiioThreads(n);
    exr::setThreads(n);
}

int threadCount() { return cv::getNumThreads(); }

}  // namespace tl
