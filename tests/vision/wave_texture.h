#pragma once
// A band-limited procedural texture for the vision tests: a sum of plane waves with periods
// 6–40 px and random directions, exact at any sub-pixel position, so moved, rotated or warped
// copies have a known motion. Linear values in about 0.05–0.85.
#include <cmath>
#include <cstdint>
#include <vector>

namespace tl::test {

class WaveTexture {
public:
    explicit WaveTexture(std::uint32_t seed, int waves = 32) {
        std::uint32_t s = seed * 2654435761u + 12345u;
        auto uniform = [&] {
            s = s * 1664525u + 1013904223u;
            return float(s >> 8) / float(1u << 24);
        };
        for (int i = 0; i < waves; ++i) {
            const float period = 6.0f + 34.0f * uniform(), angle = 6.2831853f * uniform();
            m_waves.push_back({std::cos(angle) / period, std::sin(angle) / period, 6.2831853f * uniform()});
        }
    }
    float operator()(float x, float y) const {
        float v = 0.0f;
        for (const Wave& w : m_waves) v += std::sin(6.2831853f * (w.fx * x + w.fy * y) + w.phase);
        return 0.45f + 0.4f * v / std::sqrt(float(m_waves.size())) / 1.6f;
    }

private:
    struct Wave {
        float fx, fy, phase;
    };
    std::vector<Wave> m_waves;
};

}  // namespace tl::test
