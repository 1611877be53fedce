#pragma once
// What every fuzz target (tests/fuzz/*.cpp) asks of the reader it drives, and the scratch files
// the file-based readers need. A target's body is one function,
//
//   int fuzzOne(const std::uint8_t* data, std::size_t size);
//
// built twice: into a libFuzzer program by the clang fuzz build (TL_BUILD_FUZZ, scripts/fuzz.sh)
// and into a replay program of the normal build, which ctest runs on every file of
// tests/fuzz/seeds/NAME and tests/corpus/NAME (the inputs that once failed). A reader must give a
// value or a clear error (docs/architecture.md, "What timelight promises"); anything else aborts,
// which both programs report as a failure.
#include <cstddef>
#include <cstdint>
#include <string>

#include "core/document/document.h"
#include "core/error.h"

namespace tl::fuzz {

/// The target's body (one per program).
int fuzzOne(const std::uint8_t* data, std::size_t size);

/// Aborts, printing why, unless `e` is a clear error about the input named `shown`: bad input
/// (never usage, internal or cancelled), one line, and naming `shown` in quotes.
void expectClearError(const Error& e, const std::string& shown);

/// Aborts with `what` when `condition` is false (a property the reader promises).
void expect(bool condition, const std::string& what);

/// Writes the bytes to `name` in a scratch folder of this process (created once, removed at exit)
/// and returns its path; the file is replaced by each call.
std::string scratchFile(const std::string& name, const std::uint8_t* data, std::size_t size);

/// The name the project targets give their input in messages.
inline const std::string kProjectName = "project.json";

/// The input as a project (parseDocument: strict JSON, format, mode), or nothing after checking
/// that the refusal is a clear error.
std::optional<LoadedDocument> projectFromBytes(const std::uint8_t* data, std::size_t size);

/// The frame the project targets check a document's coordinates against, as a render does once
/// the media is open.
constexpr int kFrameWidth = 64;
constexpr int kFrameHeight = 48;

/// For a mode whose reader has no check against the frame.
inline constexpr auto noFrameCheck = [](const auto&, int, int, const JsonLocation&) { return Status{}; };

/// A project target's body: the bytes as a project, the mode's reader `read(doc)` on it, then
/// `checkInFrame(document, width, height, at)` on what it read; each gives a value or a clear error.
template <class Read, class CheckInFrame>
int fuzzProject(const std::uint8_t* data, std::size_t size, Read read, CheckInFrame checkInFrame) {
    const std::optional<LoadedDocument> doc = projectFromBytes(data, size);
    if (!doc) return 0;
    const auto document = read(*doc);
    if (!document) {
        expectClearError(document.error(), kProjectName);
        return 0;
    }
    if (Status s = checkInFrame(*document, kFrameWidth, kFrameHeight, doc->at()); !s) expectClearError(s.error(), kProjectName);
    return 0;
}

}  // namespace tl::fuzz
