// Fuzz target: the sequence pattern parser (core/io/sequence.h). The input is a path; whatever
// it holds, the parser answers (a pattern or none), the syntax check agrees with it, and a parsed
// pattern numbers its frames both ways: numberOf(pathOf(n)) == n.
#include <string>

#include "core/io/sequence.h"
#include "fuzz/fuzz_support.h"

namespace tl::fuzz {

int fuzzOne(const std::uint8_t* data, std::size_t size) {
    const std::string path(reinterpret_cast<const char*>(data), size);
    const std::optional<SequencePattern> pattern = parseSequencePattern(path);
    const Status syntax = checkSequenceSyntax(path);
    expect(isSequencePattern(path) == pattern.has_value(), "isSequencePattern disagrees with parseSequencePattern");
    if (pattern) {
        expect(syntax.ok(), "a parsed pattern fails the syntax check");
        expect(pattern->padding >= 0 && pattern->padding <= 9, "a padding outside 0-9");
        for (int n : {0, 1, 7, 42, 1001, 99999, 123456789}) {
            const std::string file = pattern->pathOf(n);
            const std::optional<int> back = pattern->numberOf(file);
            expect(back && *back == n, "frame " + std::to_string(n) + " of \"" + path + "\" is named \"" + file +
                                           "\", which numberOf does not read back");
        }
    } else if (!syntax) {
        expect(syntax.error().kind == ErrorKind::Usage, "a malformed pattern is not a usage error");
        expect(!syntax.error().message.empty(), "an empty message for a malformed pattern");
    }
    // A path of this folder matched against the pattern, as a scan does.
    if (pattern) (void)pattern->numberOf(path);
    return 0;
}

}  // namespace tl::fuzz
