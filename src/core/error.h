#pragma once
// Errors at the boundaries of timelight: files, JSON, decoders and GL set-up return Expected<T>,
// which the caller must check. Inside, after validation, code does not fail.
//
// An Error's message is one sentence a user can act on, naming the file and the problem; its
// kind maps to the command line's exit status (DESIGN.md): BadInput 1, Usage 2, Internal 3,
// Cancelled 130.
#include <cassert>
#include <string>
#include <utility>
#include <variant>

namespace tl {

enum class ErrorKind { BadInput, Usage, Internal, Cancelled };

struct Error {
    ErrorKind kind = ErrorKind::BadInput;
    std::string message;

    static Error badInput(std::string m) { return {ErrorKind::BadInput, std::move(m)}; }
    static Error usage(std::string m) { return {ErrorKind::Usage, std::move(m)}; }
    static Error internal(std::string m) { return {ErrorKind::Internal, std::move(m)}; }
    static Error cancelled() { return {ErrorKind::Cancelled, "interrupted"}; }
};

/// Exit status of the command line for an error kind.
int exitStatus(ErrorKind kind);

/// Quote a path the way every message does: "shot.json". (The non-const overload keeps std::quoted,
/// found by argument-dependent lookup, from being chosen for mutable strings.)
std::string quoted(const std::string& path);
inline std::string quoted(std::string& path) { return quoted(static_cast<const std::string&>(path)); }

/// A value or an Error; a small stand-in for std::expected (C++23).
template <class T>
class [[nodiscard]] Expected {
public:
    Expected(T value) : m_v(std::in_place_index<0>, std::move(value)) {}
    Expected(Error error) : m_v(std::in_place_index<1>, std::move(error)) {}

    bool ok() const { return m_v.index() == 0; }
    explicit operator bool() const { return ok(); }

    T& value() & { assert(ok()); return std::get<0>(m_v); }
    const T& value() const& { assert(ok()); return std::get<0>(m_v); }
    T&& value() && { assert(ok()); return std::get<0>(std::move(m_v)); }
    T& operator*() & { return value(); }
    const T& operator*() const& { return value(); }
    T* operator->() { return &value(); }
    const T* operator->() const { return &value(); }

    const Error& error() const { assert(!ok()); return std::get<1>(m_v); }

private:
    std::variant<T, Error> m_v;
};

/// Expected<void>: success or an Error.
template <>
class [[nodiscard]] Expected<void> {
public:
    Expected() = default;
    Expected(Error error) : m_error(std::move(error)), m_ok(false) {}
    bool ok() const { return m_ok; }
    explicit operator bool() const { return ok(); }
    const Error& error() const { assert(!ok()); return m_error; }

private:
    Error m_error;
    bool m_ok = true;
};

using Status = Expected<void>;

}  // namespace tl
