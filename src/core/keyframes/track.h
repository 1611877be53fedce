#pragma once
// Keyframe tracks: a value of type T (float, glm::vec2/3/4, or a Shape — a vector of glm::vec2
// with the same point count at every key) as a function of time, given by keys sorted by time.
// Time is in the document's unit (frames, for timelight documents), a double so that long
// clips stay exact.
//
// Each key's interpolation governs the interval from it to the next key:
//   Step    holds the key's value until the next key's time (where the next value starts);
//   Linear  v = v_k + (v_{k+1} − v_k)·u, u = (t − t_k)/(t_{k+1} − t_k);
//   Smooth  cubic Hermite between v_k and v_{k+1} with tangents m_k, m_{k+1} (per component):
//             v = h00(u) v_k + h10(u) h m_k + h01(u) v_{k+1} + h11(u) h m_{k+1},  h = t_{k+1} − t_k.
// Outside the keys the track is clamped: the first key's value before it, the last's after.
// No keys: T{} (an empty shape); one key: its value everywhere.
//
// Tangents (the choice the text leaves open, made as Blender's default "auto clamped" handles
// do it, which an animator expects: smooth never overshoots the keys):
//   - between two smooth intervals, the non-uniform Catmull-Rom tangent
//       m_i = (v_{i+1} − v_{i−1}) / (t_{i+1} − t_{i−1}),
//     then limited per component so the curve stays monotone between keys (Fritsch–Carlson):
//     m_i = 0 where the key is a local extremum (the secants on its two sides differ in sign or
//     one is 0) and |m_i| ≤ 3·min(|Δ_{i−1}|, |Δ_i|), Δ the secant slopes of the intervals;
//   - next to a linear interval, that interval's slope (so the curve is C1 where it meets the
//     line), limited in the same way against the smooth side's secant;
//   - at the first and last key, and next to a step interval, 0: the curve eases into the clamp
//     or the hold, C1 with it.
// So a smooth track passes through every key, is C1 at every key between smooth intervals,
// and its values between two keys stay between the two keys' values.
//
// JSON: {"keys": [{"t": 0, "v": VALUE, "interp": "step" | "linear" | "smooth"}, ...]} with
// VALUE a number (float), [x, y] / [x, y, z] / [x, y, z, w] (vectors) or [[x, y], ...] (shapes);
// "interp" may be left out (linear); times strictly increasing.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>
#include <nlohmann/json_fwd.hpp>

#include "core/error.h"

namespace tl {

enum class Interp : std::uint8_t { Step, Linear, Smooth };

/// "step", "linear", "smooth": the names saved in documents.
const char* interpName(Interp i);
std::optional<Interp> interpFromName(std::string_view name);

/// A closed or open outline animated point by point (a roto shape, a stroke's control points).
using Shape = std::vector<glm::vec2>;

template <class T>
struct Key {
    double time = 0.0;
    T value{};
    Interp interp = Interp::Linear;  // from this key to the next
    bool operator==(const Key&) const = default;
};

template <class T>
class Track {
public:
    Track() = default;

    const std::vector<Key<T>>& keys() const { return m_keys; }
    std::size_t size() const { return m_keys.size(); }
    bool empty() const { return m_keys.empty(); }
    const Key<T>& operator[](std::size_t i) const { return m_keys[i]; }

    /// True when `value` can be a key of this track: always, except a shape whose point count
    /// differs from the keys already there.
    bool accepts(const T& value) const;

    /// Inserts a key at `time`, or replaces the value and interpolation of the key already at
    /// exactly that time; returns its index. Precondition: accepts(value).
    std::size_t setKey(double time, T value, Interp interp = Interp::Linear);
    void removeKey(std::size_t index);
    /// Moves key `index` to `time`, keeping the keys sorted; a key already at exactly that time
    /// is replaced by the moved one. Returns the moved key's new index.
    std::size_t moveKey(std::size_t index, double time);
    /// Precondition: accepts(value) (for a shape: the same point count).
    void setValue(std::size_t index, T value);
    void setInterp(std::size_t index, Interp interp);
    /// The index of the key within `tolerance` of `time` (the nearest one), if any.
    std::optional<std::size_t> findKey(double time, double tolerance = 0.0) const;

    /// The value at `time` (see the header comment for the formulas).
    T evaluate(double time) const;

    bool operator==(const Track&) const = default;

private:
    std::vector<Key<T>> m_keys;
};

using FloatTrack = Track<float>;
using Vec2Track = Track<glm::vec2>;
using Vec3Track = Track<glm::vec3>;
using Vec4Track = Track<glm::vec4>;
using ShapeTrack = Track<Shape>;

/// The track as JSON (see the header comment).
template <class T>
nlohmann::json trackToJson(const Track<T>& track);

/// The track a JSON value describes, or an error naming the JSON pointer of the bad field
/// (`pointer` is where `j` sits in the document, e.g. "/layers/0/opacity") and what was expected:
///   /layers/0/opacity/keys/2/v: expected an array of 2 numbers [x, y], got "left".
template <class T>
Expected<Track<T>> trackFromJson(const nlohmann::json& j, const std::string& pointer = "");

extern template class Track<float>;
extern template class Track<glm::vec2>;
extern template class Track<glm::vec3>;
extern template class Track<glm::vec4>;
extern template class Track<Shape>;

}  // namespace tl
