#pragma once
// JSON pointers as error messages show them. A pointer made of a document's own keys can hold
// anything a JSON string can: a newline ("\n" in the file) would split the one-line message, and
// a key of a megabyte would make a megabyte message.
#include <string>

namespace tl {

/// The pointer on one line and short: control characters written as escapes (\n, \t, \u0001)
/// and each token over about 60 characters cut with "...".
std::string pointerInMessage(const std::string& pointer);

}  // namespace tl
