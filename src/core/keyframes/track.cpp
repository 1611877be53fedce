#include "core/keyframes/track.h"

#include <algorithm>
#include <cassert>
#include <cmath>

#include <nlohmann/json.hpp>

#include "core/document/fields.h"

namespace tl {

const char* interpName(Interp i) {
    switch (i) {
        case Interp::Step: return "step";
        case Interp::Linear: return "linear";
        case Interp::Smooth: return "smooth";
    }
    return "linear";
}

std::optional<Interp> interpFromName(std::string_view name) {
    if (name == "step") return Interp::Step;
    if (name == "linear") return Interp::Linear;
    if (name == "smooth") return Interp::Smooth;
    return std::nullopt;
}

namespace {

// Per-component access, so one interpolation routine serves every value type.
template <class T>
struct Components;

template <>
struct Components<float> {
    template <class F>
    static float map4(const float& a, const float& b, const float& c, const float& d, F&& f) {
        return f(a, b, c, d);
    }
    static bool sameShape(const float&, const float&) { return true; }
};

template <int N>
struct VecComponents {
    using V = glm::vec<N, float, glm::defaultp>;
    template <class F>
    static V map4(const V& a, const V& b, const V& c, const V& d, F&& f) {
        V r;
        for (int i = 0; i < N; ++i) r[i] = f(a[i], b[i], c[i], d[i]);
        return r;
    }
    static bool sameShape(const V&, const V&) { return true; }
};
template <> struct Components<glm::vec2> : VecComponents<2> {};
template <> struct Components<glm::vec3> : VecComponents<3> {};
template <> struct Components<glm::vec4> : VecComponents<4> {};

template <>
struct Components<Shape> {
    template <class F>
    static Shape map4(const Shape& a, const Shape& b, const Shape& c, const Shape& d, F&& f) {
        Shape r(b.size());
        for (std::size_t i = 0; i < r.size(); ++i)
            for (int k = 0; k < 2; ++k) r[i][k] = f(a[i][k], b[i][k], c[i][k], d[i][k]);
        return r;
    }
    static bool sameShape(const Shape& a, const Shape& b) { return a.size() == b.size(); }
};

// Kind of the interval on one side of a key, for the tangent rule.
enum class Side { None, Step, Linear, Smooth };

// Limits tangent m against the secant `delta` of a smooth interval it shapes (Fritsch–Carlson:
// same sign and at most 3× the secant keeps the cubic monotone).
float limitTangent(float m, float delta) {
    if (delta == 0.0f || m * delta <= 0.0f) return 0.0f;
    float cap = 3.0f * std::abs(delta);
    return std::abs(m) > cap ? std::copysign(cap, delta) : m;
}

// Tangent at a key with value p, neighbours pl / pr at distances hl / hr, and the kinds of the
// intervals on each side (at least one of which is Smooth: the one being evaluated).
float tangent(float pl, float p, float pr, double hl, double hr, Side left, Side right) {
    if (left == Side::None || right == Side::None || left == Side::Step || right == Side::Step)
        return 0.0f;
    float dl = static_cast<float>((p - pl) / hl);
    float dr = static_cast<float>((pr - p) / hr);
    if (left == Side::Linear) return limitTangent(dl, dr);
    if (right == Side::Linear) return limitTangent(dr, dl);
    if (dl * dr <= 0.0f) return 0.0f;
    float m = static_cast<float>((hl * dl + hr * dr) / (hl + hr));
    return limitTangent(limitTangent(m, dl), dr);
}

Side sideOf(Interp i) {
    switch (i) {
        case Interp::Step: return Side::Step;
        case Interp::Linear: return Side::Linear;
        case Interp::Smooth: return Side::Smooth;
    }
    return Side::Linear;
}

}  // namespace

template <class T>
bool Track<T>::accepts(const T& value) const {
    return m_keys.empty() || Components<T>::sameShape(m_keys.front().value, value);
}

template <class T>
std::size_t Track<T>::setKey(double time, T value, Interp interp) {
    assert(accepts(value));
    auto it = std::lower_bound(m_keys.begin(), m_keys.end(), time,
                               [](const Key<T>& k, double t) { return k.time < t; });
    if (it != m_keys.end() && it->time == time) {
        it->value = std::move(value);
        it->interp = interp;
    } else {
        it = m_keys.insert(it, Key<T>{time, std::move(value), interp});
    }
    return static_cast<std::size_t>(it - m_keys.begin());
}

template <class T>
void Track<T>::removeKey(std::size_t index) {
    assert(index < m_keys.size());
    m_keys.erase(m_keys.begin() + static_cast<std::ptrdiff_t>(index));
}

template <class T>
std::size_t Track<T>::moveKey(std::size_t index, double time) {
    assert(index < m_keys.size());
    Key<T> k = std::move(m_keys[index]);
    m_keys.erase(m_keys.begin() + static_cast<std::ptrdiff_t>(index));
    return setKey(time, std::move(k.value), k.interp);
}

template <class T>
void Track<T>::setValue(std::size_t index, T value) {
    assert(index < m_keys.size());
    assert(m_keys.size() == 1 || Components<T>::sameShape(m_keys[index == 0 ? 1 : 0].value, value));
    m_keys[index].value = std::move(value);
}

template <class T>
void Track<T>::setInterp(std::size_t index, Interp interp) {
    assert(index < m_keys.size());
    m_keys[index].interp = interp;
}

template <class T>
std::optional<std::size_t> Track<T>::findKey(double time, double tolerance) const {
    std::optional<std::size_t> best;
    double bestDist = tolerance;
    for (std::size_t i = 0; i < m_keys.size(); ++i) {
        double d = std::abs(m_keys[i].time - time);
        if (d <= bestDist) {
            best = i;
            bestDist = d;
        }
    }
    return best;
}

template <class T>
T Track<T>::evaluate(double time) const {
    if (m_keys.empty()) return T{};
    if (time <= m_keys.front().time) return m_keys.front().value;
    if (time >= m_keys.back().time) return m_keys.back().value;
    // The interval [t_k, t_{k+1}) containing time.
    auto next = std::upper_bound(m_keys.begin(), m_keys.end(), time,
                                 [](double t, const Key<T>& k) { return t < k.time; });
    std::size_t k = static_cast<std::size_t>(next - m_keys.begin()) - 1;
    const Key<T>& a = m_keys[k];
    const Key<T>& b = m_keys[k + 1];
    double h = b.time - a.time;
    float u = static_cast<float>((time - a.time) / h);
    switch (a.interp) {
        case Interp::Step: return a.value;
        case Interp::Linear:
            return Components<T>::map4(a.value, a.value, b.value, b.value,
                                       [u](float, float p0, float p1, float) { return p0 + (p1 - p0) * u; });
        case Interp::Smooth: break;
    }
    bool hasPrev = k > 0, hasNext = k + 2 < m_keys.size();
    const T& prev = hasPrev ? m_keys[k - 1].value : a.value;
    const T& after = hasNext ? m_keys[k + 2].value : b.value;
    double hPrev = hasPrev ? a.time - m_keys[k - 1].time : 1.0;
    double hNext = hasNext ? m_keys[k + 2].time - b.time : 1.0;
    Side left = hasPrev ? sideOf(m_keys[k - 1].interp) : Side::None;
    Side right = hasNext ? sideOf(b.interp) : Side::None;
    float u2 = u * u, u3 = u2 * u;
    float h00 = 2 * u3 - 3 * u2 + 1, h10 = u3 - 2 * u2 + u, h01 = -2 * u3 + 3 * u2, h11 = u3 - u2;
    float hf = static_cast<float>(h);
    return Components<T>::map4(prev, a.value, b.value, after, [&](float pl, float p0, float p1, float pr) {
        float m0 = tangent(pl, p0, p1, hPrev, h, left, Side::Smooth);
        float m1 = tangent(p0, p1, pr, h, hNext, Side::Smooth, right);
        return h00 * p0 + h10 * hf * m0 + h01 * p1 + h11 * hf * m1;
    });
}

// ---- JSON ----

namespace {

using nlohmann::json;

std::string describe(const json& j) {
    return jsonExcerpt(j);
}

Error expected(const std::string& pointer, const std::string& what, const json& got) {
    return Error::badInput((pointer.empty() ? std::string("(root)") : pointer) + ": expected " + what +
                           ", got " + describe(got) + ".");
}

Error missing(const std::string& pointer, const std::string& what) {
    return Error::badInput(pointer + ": missing; expected " + what + ".");
}

std::optional<Error> readFloat(const json& j, const std::string& ptr, float& out) {
    if (!j.is_number()) return expected(ptr, "a number", j);
    double v = j.get<double>();
    if (!std::isfinite(v) || std::abs(v) > 3.4e38) return expected(ptr, "a finite number", j);
    out = static_cast<float>(v);
    return std::nullopt;
}

template <int N>
std::optional<Error> readVec(const json& j, const std::string& ptr, glm::vec<N, float, glm::defaultp>& out) {
    static const char* kForm[] = {"", "[x]", "[x, y]", "[x, y, z]", "[x, y, z, w]"};
    std::string what = "an array of " + std::to_string(N) + " numbers " + kForm[N];
    if (!j.is_array() || j.size() != N) return expected(ptr, what, j);
    for (int i = 0; i < N; ++i)
        if (auto e = readFloat(j[static_cast<std::size_t>(i)], ptr + "/" + std::to_string(i), out[i])) return e;
    return std::nullopt;
}

std::optional<Error> readValue(const json& j, const std::string& ptr, float& out) { return readFloat(j, ptr, out); }
std::optional<Error> readValue(const json& j, const std::string& ptr, glm::vec2& out) { return readVec<2>(j, ptr, out); }
std::optional<Error> readValue(const json& j, const std::string& ptr, glm::vec3& out) { return readVec<3>(j, ptr, out); }
std::optional<Error> readValue(const json& j, const std::string& ptr, glm::vec4& out) { return readVec<4>(j, ptr, out); }
std::optional<Error> readValue(const json& j, const std::string& ptr, Shape& out) {
    if (!j.is_array()) return expected(ptr, "an array of points [[x, y], ...]", j);
    out.resize(j.size());
    for (std::size_t i = 0; i < j.size(); ++i)
        if (auto e = readVec<2>(j[i], ptr + "/" + std::to_string(i), out[i])) return e;
    return std::nullopt;
}

json writeValue(float v) { return v; }
json writeValue(const glm::vec2& v) { return json::array({v.x, v.y}); }
json writeValue(const glm::vec3& v) { return json::array({v.x, v.y, v.z}); }
json writeValue(const glm::vec4& v) { return json::array({v.x, v.y, v.z, v.w}); }
json writeValue(const Shape& s) {
    json a = json::array();
    for (glm::vec2 p : s) a.push_back(writeValue(p));
    return a;
}

std::string numberText(double t) {
    json j = t;
    return j.dump();
}

}  // namespace

template <class T>
nlohmann::json trackToJson(const Track<T>& track) {
    json keys = json::array();
    for (const Key<T>& k : track.keys())
        keys.push_back({{"t", k.time}, {"v", writeValue(k.value)}, {"interp", interpName(k.interp)}});
    return {{"keys", std::move(keys)}};
}

template <class T>
Expected<Track<T>> trackFromJson(const nlohmann::json& j, const std::string& pointer) {
    if (!j.is_object()) return expected(pointer, "a track object {\"keys\": [...]}", j);
    auto keysIt = j.find("keys");
    if (keysIt == j.end()) return missing(pointer + "/keys", "an array of keys");
    const json& keys = *keysIt;
    std::string keysPtr = pointer + "/keys";
    if (!keys.is_array()) return expected(keysPtr, "an array of keys", keys);
    std::vector<Key<T>> out;
    out.reserve(keys.size());
    for (std::size_t i = 0; i < keys.size(); ++i) {
        const json& kj = keys[i];
        std::string kp = keysPtr + "/" + std::to_string(i);
        if (!kj.is_object()) return expected(kp, "a key object {\"t\": time, \"v\": value}", kj);
        Key<T> key;
        auto t = kj.find("t");
        if (t == kj.end()) return missing(kp + "/t", "a number (the key's time)");
        if (!t->is_number() || !std::isfinite(t->get<double>())) return expected(kp + "/t", "a number (the key's time)", *t);
        key.time = t->get<double>();
        if (!out.empty() && !(key.time > out.back().time))
            return Error::badInput(kp + "/t: " + numberText(key.time) + " is not after the previous key's time " +
                                   numberText(out.back().time) + " (keys are sorted by time, each time once).");
        auto v = kj.find("v");
        if (v == kj.end()) return missing(kp + "/v", "the key's value");
        if (auto e = readValue(*v, kp + "/v", key.value)) return *e;
        if (!out.empty() && !Components<T>::sameShape(out.front().value, key.value)) {
            if constexpr (std::is_same_v<T, Shape>)
                return Error::badInput(kp + "/v: has " + std::to_string(key.value.size()) + " points; " + keysPtr +
                                       "/0/v has " + std::to_string(out.front().value.size()) +
                                       " (every key of a shape track needs the same point count).");
        }
        if (auto in = kj.find("interp"); in != kj.end()) {
            std::optional<Interp> parsed;
            if (in->is_string()) parsed = interpFromName(in->get<std::string>());
            if (!parsed) return expected(kp + "/interp", "\"step\", \"linear\" or \"smooth\"", *in);
            key.interp = *parsed;
        }
        out.push_back(std::move(key));
    }
    Track<T> track;
    for (Key<T>& k : out) track.setKey(k.time, std::move(k.value), k.interp);
    return track;
}

template class Track<float>;
template class Track<glm::vec2>;
template class Track<glm::vec3>;
template class Track<glm::vec4>;
template class Track<Shape>;

template nlohmann::json trackToJson(const Track<float>&);
template nlohmann::json trackToJson(const Track<glm::vec2>&);
template nlohmann::json trackToJson(const Track<glm::vec3>&);
template nlohmann::json trackToJson(const Track<glm::vec4>&);
template nlohmann::json trackToJson(const Track<Shape>&);
template Expected<Track<float>> trackFromJson(const nlohmann::json&, const std::string&);
template Expected<Track<glm::vec2>> trackFromJson(const nlohmann::json&, const std::string&);
template Expected<Track<glm::vec3>> trackFromJson(const nlohmann::json&, const std::string&);
template Expected<Track<glm::vec4>> trackFromJson(const nlohmann::json&, const std::string&);
template Expected<Track<Shape>> trackFromJson(const nlohmann::json&, const std::string&);

}  // namespace tl
