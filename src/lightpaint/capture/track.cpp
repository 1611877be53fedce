#include "lightpaint/capture/track.h"

#include <cmath>
#include <limits>

#include <glm/geometric.hpp>
#include <opencv2/imgproc.hpp>

namespace tl::lightpaint {

namespace {

cv::Mat greyOf(ConstImageView rgb) {
    cv::Mat g(rgb.height(), rgb.width(), CV_32F);
    for (int y = 0; y < rgb.height(); ++y) {
        const float* s = rgb.row<float>(y);
        float* d = g.ptr<float>(y);
        for (int x = 0; x < rgb.width(); ++x) d[x] = (s[3 * x] + s[3 * x + 1] + s[3 * x + 2]) * (1.0f / 3.0f);
    }
    return g;
}

}  // namespace

TrackSample LightTracker::feed(ConstImageView rgb, const Detection& det) {
    cv::Mat grey = greyOf(rgb);
    TrackSample out;
    const int w = rgb.width(), h = rgb.height();
    if (!m_active) {
        // Start on a detected region: the one nearest the left edge (the light enters from the
        // left), ties by area; or the largest.
        const LightRegion* best = nullptr;
        for (const LightRegion& r : det.regions) {
            if (!best) { best = &r; continue; }
            if (m_p.enterFromLeft) {
                const float a = r.centre.x - 0.5f * r.size, b = best->centre.x - 0.5f * best->size;
                if (a < b - 2.0f || (std::abs(a - b) <= 2.0f && r.area > best->area)) best = &r;
            } else if (r.area > best->area) {
                best = &r;
            }
        }
        if (best) {
            m_active = true;
            m_pos = best->centre;
            m_vel = {0, 0};
            m_size = best->size;
            m_unseen = 0;
            m_age = 1;
            out = {TrackState::Seen, m_pos, m_size, best->label};
        }
        m_prevGrey = grey;
        return out;
    }
    const float steps = static_cast<float>(m_unseen + 1);
    const glm::vec2 q = m_pos + m_vel * steps;
    const float dev = std::max(m_p.minSearchPx, m_p.maxDeviation * m_size);
    float radius = dev * std::sqrt(steps) + glm::length(m_vel);
    if (m_age < 2) radius = std::max(radius, m_p.maxSpeedPx);
    // SSD of the previous frame's patch around the last position over the window around q.
    glm::vec2 match = q;
    const int half = static_cast<int>(std::ceil(m_size)) + 4;
    const int px = static_cast<int>(std::floor(m_pos.x)), py = static_cast<int>(std::floor(m_pos.y));
    cv::Rect tpl(px - half, py - half, 2 * half + 1, 2 * half + 1);
    tpl &= cv::Rect(0, 0, w, h);
    if (tpl.width > 4 && tpl.height > 4 && m_unseen == 0) {
        const int r = static_cast<int>(std::ceil(radius));
        const int cx = static_cast<int>(std::floor(q.x)), cy = static_cast<int>(std::floor(q.y));
        // The window holds the template at every translation whose patch centre is within r of q.
        cv::Rect win(cx - r - (px - tpl.x), cy - r - (py - tpl.y), 2 * r + tpl.width, 2 * r + tpl.height);
        win &= cv::Rect(0, 0, w, h);
        if (win.width >= tpl.width && win.height >= tpl.height) {
            cv::Mat ssd;
            cv::matchTemplate(grey(win), m_prevGrey(tpl), ssd, cv::TM_SQDIFF);
            double minV;
            cv::Point loc;
            cv::minMaxLoc(ssd, &minV, nullptr, &loc, nullptr);
            match = m_pos + glm::vec2(static_cast<float>(win.x + loc.x - tpl.x), static_cast<float>(win.y + loc.y - tpl.y));
        }
    }
    const LightRegion* best = nullptr;
    float bestD = std::numeric_limits<float>::max();
    for (const LightRegion& r : det.regions) {
        if (std::abs(r.size - m_size) >= m_p.maxSizeChange * m_size) continue;
        if (glm::length(r.centre - q) > radius) continue;
        const float d = glm::length(r.centre - match);
        if (d < bestD) { bestD = d; best = &r; }
    }
    bool reacquired = false;
    if (!best) {
        // A jump the prediction missed (the turn between passes, a sudden swing): the region of
        // the light's size nearest the prediction within maxSpeedPx per frame of the last sighting.
        for (const LightRegion& r : det.regions) {
            if (std::abs(r.size - m_size) >= m_p.maxSizeChange * m_size) continue;
            if (glm::length(r.centre - m_pos) > m_p.maxSpeedPx * steps) continue;
            const float d = glm::length(r.centre - q);
            if (d < bestD) { bestD = d; best = &r; }
        }
        reacquired = best != nullptr;
    }
    if (best && reacquired) {
        m_vel = {0.0f, 0.0f};
        m_pos = best->centre;
        m_size = 0.8f * m_size + 0.2f * best->size;
        m_unseen = 0;
        m_age = 1;
        out = {TrackState::Seen, m_pos, best->size, best->label};
    } else if (best) {
        const glm::vec2 delta = (best->centre - m_pos) / steps;
        m_vel = (m_unseen == 0 && m_age >= 2) ? 0.5f * (m_vel + delta) : delta;
        m_pos = best->centre;
        m_size = 0.8f * m_size + 0.2f * best->size;
        m_unseen = 0;
        ++m_age;
        out = {TrackState::Seen, m_pos, best->size, best->label};
    } else if (++m_unseen <= m_p.maxOcclusionFrames) {
        out = {TrackState::Occluded, q, m_size, 0};
    } else {
        m_active = false;  // lost: the next frame starts a new track
    }
    m_prevGrey = grey;
    return out;
}

void fillOcclusions(std::vector<TrackSample>& t) {
    const int n = static_cast<int>(t.size());
    for (int i = 0; i < n; ++i) {
        if (t[i].state != TrackState::Occluded) continue;
        int a = i - 1, b = i;
        while (b < n && t[b].state == TrackState::Occluded) ++b;
        const bool before = a >= 0 && t[a].state == TrackState::Seen;
        const bool after = b < n && t[b].state == TrackState::Seen;
        for (int k = i; k < b; ++k) {
            if (!before || !after) { t[k].state = TrackState::None; continue; }
            const float u = static_cast<float>(k - a) / static_cast<float>(b - a);
            t[k].position = t[a].position + (t[b].position - t[a].position) * u;
            t[k].size = t[a].size + (t[b].size - t[a].size) * u;
        }
        i = b - 1;
    }
}

}  // namespace tl::lightpaint
