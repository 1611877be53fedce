#include "lightpaint/sample_capture.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include "core/io/image_io.h"
#include "core/io/video.h"
#include "core/parallel.h"

namespace tl::lightpaint {

namespace {

glm::vec3 albedoAt(const SampleCaptureParams& p, float x, float y) {
    const float u = x / p.width, v = y / p.height;
    if (v > 0.82f) return {0.55f, 0.5f, 0.45f};                        // floor band
    if (u > 0.12f && u < 0.3f && v > 0.2f && v < 0.5f) return {0.8f, 0.25f, 0.2f};
    if (u > 0.42f && u < 0.58f && v > 0.45f && v < 0.75f) return {0.2f, 0.65f, 0.3f};
    if (u > 0.7f && u < 0.9f && v > 0.15f && v < 0.4f) return {0.25f, 0.35f, 0.85f};
    // Faint vertical stripes: structure for the guide and the trimmed mean.
    const float s = 0.06f * std::sin(x * 0.35f);
    return {0.62f + s, 0.62f + s, 0.6f + s};
}

bool insideEllipse(glm::vec2 q, glm::vec2 c, glm::vec2 r) {
    const glm::vec2 d = (q - c) / r;
    return glm::dot(d, d) <= 1.0f;
}

float poleX0(const SampleCaptureParams& p) { return 0.63f * p.width; }
constexpr float kPoleWidth = 5.0f;

}  // namespace

int sampleFrameCount(const SampleCaptureParams& p) { return p.ambientFrames + 2 * p.passFrames; }

int samplePass(const SampleCaptureParams& p, int f) {
    if (f < p.ambientFrames) return -1;
    return f - p.ambientFrames < p.passFrames ? 0 : 1;
}

std::optional<glm::vec2> sampleLightPosition(const SampleCaptureParams& p, int f) {
    const int pass = samplePass(p, f);
    if (pass < 0) return std::nullopt;
    const int k = (f - p.ambientFrames) % p.passFrames;
    const float u = static_cast<float>(k) / (p.passFrames - 1);
    const float x0 = 0.02f * p.width, x1 = 0.98f * p.width;
    const float x = pass == 0 ? x0 + (x1 - x0) * u : x1 - (x1 - x0) * u;
    const float phase = pass == 0 ? 0.0f : 3.14159265f * 0.5f;
    const float yc = (pass == 0 ? 0.42f : 0.5f) * p.height, amp = 0.24f * p.height;
    const float y = yc + amp * std::sin(2.0f * 3.14159265f * k / p.wavePeriod + phase);
    return glm::vec2(x, y);
}

std::optional<std::pair<glm::vec2, glm::vec2>> samplePerson(const SampleCaptureParams& p, int f) {
    auto l = sampleLightPosition(p, f);
    if (!l || !p.person) return std::nullopt;
    const float dir = samplePass(p, f) == 0 ? 1.0f : -1.0f;
    const glm::vec2 r{0.07f * p.width, 0.42f * p.height};
    const glm::vec2 c{l->x - dir * (r.x + 0.05f * p.width), 0.68f * p.height};
    return std::make_pair(c, r);
}

void addTrueLighting(const SampleCaptureParams& p, glm::vec2 q, float scale, ImageView out) {
    const float h = p.heightPx, I = p.peak * h * h;
    for (int y = 0; y < p.height; ++y) {
        float* o = out.row<float>(y);
        for (int x = 0; x < p.width; ++x) {
            const float px = x + 0.5f, py = y + 0.5f;
            if (p.pole && px >= poleX0(p) && px < poleX0(p) + kPoleWidth) continue;  // in front of the light
            const float dx = q.x - px, dy = q.y - py;
            const float d = std::sqrt(dx * dx + dy * dy + h * h);
            const float E = scale * I * h / (d * d * d);
            const glm::vec3 a = albedoAt(p, px, py);
            o[3 * x] += a.x * E;
            o[3 * x + 1] += a.y * E;
            o[3 * x + 2] += a.z * E;
        }
    }
}

Image trueAmbient(const SampleCaptureParams& p) {
    Image out(p.width, p.height, 3, PixelType::Float);
    for (int y = 0; y < p.height; ++y)
        for (int x = 0; x < p.width; ++x) {
            const float px = x + 0.5f, py = y + 0.5f;
            glm::vec3 a = albedoAt(p, px, py) * p.ambient;
            if (p.pole && px >= poleX0(p) && px < poleX0(p) + kPoleWidth) a = glm::vec3(0.05f * p.ambient);
            for (int c = 0; c < 3; ++c) out.row<float>(y)[3 * x + c] = a[c];
        }
    return out;
}

namespace {

/// A standard normal value that depends on (frame, x, y, channel) alone (whatever the thread
/// count): splitmix64 of the coordinates, Box-Muller.
float gaussianAt(int f, int x, int y, int c) {
    auto mix = [](std::uint64_t z) {
        z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
        z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
        return z ^ (z >> 31);
    };
    const std::uint64_t key = (static_cast<std::uint64_t>(f) << 40) ^ (static_cast<std::uint64_t>(y) << 24) ^
                              (static_cast<std::uint64_t>(x) << 4) ^ static_cast<std::uint64_t>(c);
    const std::uint64_t a = mix(key + 0x9e3779b97f4a7c15ull), b = mix(a + 0x9e3779b97f4a7c15ull);
    const double u1 = (static_cast<double>(a >> 11) + 1.0) / 9007199254740993.0;  // (0, 1]
    const double u2 = static_cast<double>(b >> 11) / 9007199254740992.0;
    return static_cast<float>(std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2));
}

}  // namespace

Image renderSampleCaptureFrame(const SampleCaptureParams& p, int f) {
    Image out(p.width, p.height, 3, PixelType::U8);
    auto light = sampleLightPosition(p, f);
    auto person = samplePerson(p, f);
    const float h = p.heightPx, I = p.peak * h * h, zp = 0.5f;
    const float inv = 1.0f / p.gamma;
    parallelFor(p.height, [&](int y0, int y1) {
    for (int y = y0; y < y1; ++y) {
        std::uint8_t* o = out.row<std::uint8_t>(y);
        for (int x = 0; x < p.width; ++x) {
            const glm::vec2 q{x + 0.5f, y + 0.5f};
            glm::vec3 a = albedoAt(p, q.x, q.y);
            float E = 0.0f;
            if (light) {
                const float dx = light->x - q.x, dy = light->y - q.y;
                const float d = std::sqrt(dx * dx + dy * dy + h * h);
                E = I * h / (d * d * d);
                // Shadow: the segment to the light crosses the person's plane at z = h/2.
                if (person && insideEllipse(q + (*light - q) * zp, person->first, person->second)) E = 0.0f;
            }
            glm::vec3 L = a * (p.ambient + E);
            if (person && insideEllipse(q, person->first, person->second)) L = glm::vec3(0.03f * p.ambient);
            if (light && glm::length(q - *light) <= p.lightRadius) L = glm::vec3(4.0f);
            if (p.pole && q.x >= poleX0(p) && q.x < poleX0(p) + kPoleWidth) L = glm::vec3(0.05f * p.ambient);
            for (int c = 0; c < 3; ++c) {
                // Noise before the clip, as on a sensor: the saturated light stays at 255.
                float v = std::pow(std::max(0.0f, L[c]), inv) * 255.0f;
                if (p.noise > 0.0f) v += p.noise * gaussianAt(f, x, y, c);
                o[3 * x + c] = static_cast<std::uint8_t>(std::lround(std::clamp(v, 0.0f, 255.0f)));
            }
        }
    }
    });
    return out;
}

Status writeSampleCapture(const SampleCaptureParams& p, const std::string& path) {
    const int n = sampleFrameCount(p);
    if (path.size() > 4 && path.substr(path.size() - 4) == ".mkv") {
        VideoWriteOptions o;
        o.codec = VideoCodec::FFV1;
        o.fps = 30.0;
        auto w = VideoWriter::create(path, p.width, p.height, o);
        if (!w) return w.error();
        for (int f = 0; f < n; ++f) {
            Image frame = renderSampleCaptureFrame(p, f);
            if (Status s = (*w)->write(frame.view()); !s) return s;
        }
        return (*w)->finish();
    }
    for (int f = 0; f < n; ++f) {
        char name[512];
        std::snprintf(name, sizeof name, path.c_str(), f);
        if (Status s = writeImage(name, renderSampleCaptureFrame(p, f)); !s) return s;
    }
    return {};
}

}  // namespace tl::lightpaint
