#pragma once
// Numbered image sequences: "shot_%05d.exr" (printf style, %d without padding too) or
// "shot.####.exr" (one # per digit). Discovery lists the folder once, finds the first and last
// frame numbers (any start: 0, 1, 1001 as VFX does) and reports the gaps. As a FrameSource,
// index i is file number first + i; reading a frame in a gap is an error naming the file.
#include <optional>
#include <string>
#include <vector>

#include "core/io/frame_source.h"

namespace tl {

struct SequencePattern {
    std::string prefix;  // path up to the number
    std::string suffix;  // after the number, e.g. ".exr"
    int padding = 0;     // minimum digits; 0 = no padding (%d)

    std::string pathOf(int number) const;
    /// The frame number in `path` if it matches this pattern.
    std::optional<int> numberOf(const std::string& path) const;
};

/// An error (usage) when the file name holds what looks like a pattern but is not one timelight
/// reads: "%010d" (over 9 digits), two runs of '#', more than 9 '#'. Without it
/// such a path would be taken as one file of that literal name.
Status checkSequenceSyntax(const std::string& path);

/// The pattern in a path, or nullopt when it has none.
std::optional<SequencePattern> parseSequencePattern(const std::string& path);
bool isSequencePattern(const std::string& path);

struct SequenceScan {
    int first = 0;
    int last = -1;
    std::vector<int> missing;  // numbers in [first, last] with no file
    int count() const { return last - first + 1; }
};

/// The most numbers a sequence spans from its first frame to its last, gaps included.
constexpr int kMaxSequenceSpan = 10'000'000;

/// The frames of a sequence on disk; an error when none exists or they span over kMaxSequenceSpan.
Expected<SequenceScan> scanSequence(const SequencePattern& pattern, const std::string& shownPath);

class ImageSequence : public FrameSource {
public:
    static Expected<std::unique_ptr<ImageSequence>> open(const std::string& patternPath,
                                                         const ReadLimits& limits = defaultReadLimits());
    const SourceInfo& info() const override { return m_info; }
    Expected<Image> read(int index) override;
    const std::string& id() const override { return m_id; }
    const SequenceScan& scan() const { return m_scan; }
    const SequencePattern& pattern() const { return m_pattern; }

private:
    ImageSequence() = default;
    SequencePattern m_pattern;
    SequenceScan m_scan;
    SourceInfo m_info;
    ReadLimits m_limits;
    std::string m_id;
    std::string m_shown;
};

}  // namespace tl
