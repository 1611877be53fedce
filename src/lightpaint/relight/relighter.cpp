#include "lightpaint/relight/relighter.h"

#include <algorithm>

namespace tl::lightpaint {

float* Coefficients::column(int light) {
    auto& v = m_terms[light];
    if (v.empty()) v.assign(static_cast<std::size_t>(m_width) * 3, 0.0f);
    return v.data();
}

void Coefficients::add(const Coefficients& o, float scale) {
    for (const auto& [light, v] : o.m_terms) {
        float* d = column(light);
        for (std::size_t i = 0; i < v.size(); ++i) d[i] += scale * v[i];
    }
}

Expected<std::shared_ptr<Relighter>> Relighter::create(std::shared_ptr<const CaptureBundle> bundle,
                                                       const RelightParams& params) {
    auto r = std::make_shared<Relighter>();
    r->m_bundle = bundle;
    r->m_p = params;
    const auto& lights = bundle->lights();
    if (lights.empty()) return Error::badInput(quoted(bundle->folder().string()) + " holds no lighting images.");
    const int w = bundle->width(), h = bundle->height();
    int layers = 0;
    for (const CapturedLight& l : lights) layers = std::max(layers, l.layer + 1);
    std::vector<glm::vec2> all, left, right;
    for (int i = 0; i < static_cast<int>(lights.size()); ++i) {
        const CapturedLight& l = lights[i];
        if (l.layer != 0) continue;
        all.push_back(l.position);
        r->m_allIds.push_back(i);
        if (l.person == Side::Left) { left.push_back(l.position); r->m_leftIds.push_back(i); }
        else { right.push_back(l.position); r->m_rightIds.push_back(i); }
    }
    r->m_all = Interpolator2D::build(all, w, h, params.method, params.shepardEpsilon);
    if (params.personAware) {
        r->m_left = Interpolator2D::build(left, w, h, params.method, params.shepardEpsilon);
        r->m_right = Interpolator2D::build(right, w, h, params.method, params.shepardEpsilon);
    }
    if (layers > 1) {
        std::vector<float> sizes;
        std::vector<int> ls;
        for (const CapturedLight& l : lights) { sizes.push_back(l.size); ls.push_back(l.layer); }
        std::vector<float> d = depthsFromSizes(sizes, ls);
        std::vector<glm::vec3> p3;
        for (std::size_t i = 0; i < lights.size(); ++i) p3.push_back({lights[i].position, d[i]});
        r->m_sculpt = std::make_unique<Sculpt3D>(p3, ls, w, h, 0.5f * static_cast<float>(std::max(w, h)));
        r->m_defaultDepth = r->m_sculpt->layerDepths()[0];
    }
    return r;
}

void Relighter::addLight(glm::vec2 p, float depth, glm::vec3 E, Coefficients& out) const {
    const int w = width();
    Weights ws;
    auto uniform = [&](int light, glm::vec3 e) {
        float* c = out.column(light);
        for (int x = 0; x < w; ++x) {
            c[3 * x] += e.x;
            c[3 * x + 1] += e.y;
            c[3 * x + 2] += e.z;
        }
    };
    if (m_sculpt && depth > 0.0f) {
        m_sculpt->weightsAt({p, depth}, ws);
        for (const Weight& x : ws) uniform(x.light, E * x.w);
        return;
    }
    const bool aware = m_p.personAware && !m_left.empty() && !m_right.empty();
    if (!aware) {
        m_all.weightsAt(p, ws);
        for (const Weight& x : ws) uniform(m_allIds[x.light], E * x.w);
        return;
    }
    Weights wl, wr;
    m_left.weightsAt(p, wl);
    m_right.weightsAt(p, wr);
    const auto& L = m_bundle->lights();
    constexpr float kDelta = 0.05f;
    const float invR = 1.0f / m_p.rampPx;
    // χ of an image at column c: person on the left, smoothstep((c + ½ − x_i)/r); on the right,
    // smoothstep((x_i − c − ½)/r). Branch-free so the column loops vectorize.
    auto chi = [invR](float u) {
        u = std::min(1.0f, std::max(0.0f, u * invR));
        return u * u * (3.0f - 2.0f * u);
    };
    // D(x) first; then 1/max(D, δ) and the fallback's share max(0, 1 − D/δ), once per column.
    thread_local std::vector<float> D, invD, fb;
    D.assign(w, 0.0f);
    invD.resize(w);
    fb.resize(w);
    for (const Weight& x : wl) {
        const float xi = L[m_leftIds[x.light]].position.x - 0.5f;
        for (int c = 0; c < w; ++c) D[c] += x.w * chi(c - xi);
    }
    for (const Weight& x : wr) {
        const float xi = L[m_rightIds[x.light]].position.x - 0.5f;
        for (int c = 0; c < w; ++c) D[c] += x.w * chi(xi - c);
    }
    for (int c = 0; c < w; ++c) {
        invD[c] = 1.0f / std::max(D[c], kDelta);
        fb[c] = std::max(0.0f, 1.0f - D[c] / kDelta) * 0.5f;
    }
    auto addSet = [&](const Weights& set, const std::vector<int>& ids, bool personLeft) {
        for (const Weight& x : set) {
            const float xi = L[ids[x.light]].position.x - 0.5f;
            float* col = out.column(ids[x.light]);
            const float wi = x.w;
            for (int c = 0; c < w; ++c) {
                const float ch = personLeft ? chi(c - xi) : chi(xi - c);
                const float k = wi * (ch * invD[c] + fb[c]);
                col[3 * c] += E.x * k;
                col[3 * c + 1] += E.y * k;
                col[3 * c + 2] += E.z * k;
            }
        }
    };
    addSet(wl, m_leftIds, true);
    addSet(wr, m_rightIds, false);
}

std::unordered_map<int, std::vector<float>> Relighter::columnWeights(glm::vec2 p, float depth) const {
    Coefficients c(width());
    addLight(p, depth, glm::vec3(1.0f), c);
    std::unordered_map<int, std::vector<float>> out;
    for (const auto& [light, v] : c.terms()) {
        std::vector<float> w(width());
        for (int x = 0; x < width(); ++x) w[x] = v[3 * x];
        out[light] = w;
    }
    return out;
}

}  // namespace tl::lightpaint
