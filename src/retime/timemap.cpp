#include "retime/timemap.h"

#include <algorithm>
#include <cmath>

namespace tl::retime {

double evaluateTimeMap(const std::vector<TimeKey>& keys, double t) {
    if (keys.empty() || t < keys.front().t) return t;
    // The last key with t_k <= t.
    auto it = std::upper_bound(keys.begin(), keys.end(), t, [](double v, const TimeKey& k) { return v < k.t; });
    const TimeKey& k = *(it - 1);
    return k.t + k.shift + k.speed * (t - k.t);
}

std::vector<TimeKey> freezeKeys(double from, double inputTime) { return {TimeKey{from, inputTime - from, 0.0}}; }

std::vector<TimeKey> loopKeys(double from, double loopStart, double loopEnd, double until) {
    std::vector<TimeKey> keys;
    const double period = loopEnd - loopStart;
    if (period <= 0) return keys;
    for (double t = from; t < until; t += period) keys.push_back({t, loopStart - t, 1.0});
    return keys;
}

int nearestFrame(double tau, int frameCount) {
    const double r = std::floor(tau + 0.5);
    return int(std::clamp(r, 0.0, double(std::max(0, frameCount - 1))));
}

}  // namespace tl::retime
