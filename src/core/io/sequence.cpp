#include "core/io/sequence.h"

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <regex>
#include <set>

#include "core/io/image_io.h"

namespace tl {

namespace fs = std::filesystem;

std::string SequencePattern::pathOf(int number) const {
    char digits[32];
    std::snprintf(digits, sizeof digits, "%0*d", padding, number);
    return prefix + digits + suffix;
}

std::optional<int> SequencePattern::numberOf(const std::string& path) const {
    if (path.size() <= prefix.size() + suffix.size()) return std::nullopt;
    if (path.compare(0, prefix.size(), prefix) != 0) return std::nullopt;
    if (path.compare(path.size() - suffix.size(), suffix.size(), suffix) != 0) return std::nullopt;
    std::string digits = path.substr(prefix.size(), path.size() - prefix.size() - suffix.size());
    if (digits.empty() || digits.size() > 9 || !std::all_of(digits.begin(), digits.end(), ::isdigit)) return std::nullopt;
    // A padded pattern matches exactly its width (or more digits for numbers that need them);
    // an unpadded one matches numbers without leading zeros.
    if (padding > 0 && digits.size() < static_cast<std::size_t>(padding)) return std::nullopt;
    if (padding > 0 && digits.size() > static_cast<std::size_t>(padding) && digits[0] == '0') return std::nullopt;
    if (padding == 0 && digits.size() > 1 && digits[0] == '0') return std::nullopt;
    return std::stoi(digits);
}

std::optional<SequencePattern> parseSequencePattern(const std::string& path) {
    // Only the file name may hold the pattern.
    std::size_t nameStart = path.find_last_of('/');
    nameStart = nameStart == std::string::npos ? 0 : nameStart + 1;
    static const std::regex printfStyle("%(0?([0-9]+))?d");
    std::smatch m;
    std::string name = path.substr(nameStart);
    if (std::regex_search(name, m, printfStyle)) {
        SequencePattern p;
        p.prefix = path.substr(0, nameStart) + m.prefix().str();
        p.suffix = m.suffix().str();
        // The width is counted before it is converted: "%08888888882d" would overflow an int.
        std::string width = m[2].str();
        width.erase(0, std::min(width.find_first_not_of('0'), width.size()));
        if (width.size() > 1) return std::nullopt;  // over 9 digits
        p.padding = width.empty() ? 0 : width[0] - '0';
        return p;
    }
    auto hash = name.find('#');
    if (hash != std::string::npos) {
        auto end = name.find_first_not_of('#', hash);
        if (end == std::string::npos) end = name.size();
        if (name.find('#', end) != std::string::npos) return std::nullopt;  // two runs of #
        SequencePattern p;
        p.prefix = path.substr(0, nameStart) + name.substr(0, hash);
        p.suffix = name.substr(end);
        p.padding = static_cast<int>(end - hash);
        if (p.padding > 9) return std::nullopt;
        return p;
    }
    return std::nullopt;
}

bool isSequencePattern(const std::string& path) { return parseSequencePattern(path).has_value(); }

Status checkSequenceSyntax(const std::string& path) {
    if (isSequencePattern(path)) return {};
    const std::size_t slash = path.find_last_of('/');
    const std::string name = slash == std::string::npos ? path : path.substr(slash + 1);
    static const std::regex printfLike("%[0-9]*d");
    if (std::regex_search(name, printfLike) || name.find('#') != std::string::npos)
        return Error::usage(quoted(path) + ": not a sequence pattern timelight reads: use %d or %0Nd, or N '#', with N from 1 to 9 digits.");
    return {};
}

Expected<SequenceScan> scanSequence(const SequencePattern& pattern, const std::string& shownPath) {
    fs::path dir = fs::path(pattern.prefix + "0").parent_path();
    fs::path listDir = dir.empty() ? fs::path(".") : dir;
    std::error_code ec;
    if (!fs::is_directory(listDir, ec))
        return Error::badInput(quoted(shownPath) + ": the folder " + quoted(listDir.string()) + " does not exist.");
    std::set<int> numbers;
    for (fs::directory_iterator it(listDir, ec), end; !ec && it != end; it.increment(ec)) {
        const fs::directory_entry& e = *it;
        std::error_code fileEc;
        if (!e.is_regular_file(fileEc)) continue;  // folders, devices, dangling links, link loops
        std::string p = dir.empty() ? e.path().filename().string() : (dir / e.path().filename()).string();
        if (auto n = pattern.numberOf(p)) numbers.insert(*n);
    }
    if (ec) return Error::badInput(quoted(shownPath) + ": the folder " + quoted(listDir.string()) + " cannot be listed (" + ec.message() + ").");
    if (numbers.empty()) return Error::badInput(quoted(shownPath) + ": no frames of this sequence exist.");
    SequenceScan s;
    s.first = *numbers.begin();
    s.last = *numbers.rbegin();
    // Every number between the first and last frame is a frame or a gap the scan lists: a stray
    // file numbered far away (frame_999999999.png beside frame_0001.png) would make a billion
    // of them, in memory, one by one.
    if (std::int64_t(s.last) - s.first >= kMaxSequenceSpan)
        return Error::badInput(quoted(shownPath) + ": its frames are numbered from " + std::to_string(s.first) + " to " +
                               std::to_string(s.last) + ", more than " + std::to_string(kMaxSequenceSpan) +
                               " numbers; a stray file of another numbering is in the folder.");
    for (int n = s.first; n <= s.last; ++n)
        if (!numbers.count(n)) s.missing.push_back(n);
    return s;
}

Expected<std::unique_ptr<ImageSequence>> ImageSequence::open(const std::string& patternPath, const ReadLimits& limits) {
    auto pattern = parseSequencePattern(patternPath);
    if (!pattern) return Error::badInput(quoted(patternPath) + ": not a sequence pattern (use name_%05d.exr or name.####.exr).");
    auto scan = scanSequence(*pattern, patternPath);
    if (!scan) return scan.error();
    auto first = readImageSpec(pattern->pathOf(scan->first));
    if (!first) return first.error();
    std::unique_ptr<ImageSequence> seq(new ImageSequence());
    seq->m_pattern = *pattern;
    seq->m_scan = *scan;
    seq->m_limits = limits;
    seq->m_shown = patternPath;
    seq->m_info.width = first->width;
    seq->m_info.height = first->height;
    seq->m_info.channels = std::min(first->channels, 4);
    seq->m_info.type = first->type;
    seq->m_info.frameCount = scan->count();
    seq->m_info.bitDepth = static_cast<int>(bytesPerSample(first->type) * 8);
    std::string ext = fs::path(patternPath).extension().string();
    seq->m_info.description = (ext.empty() ? std::string("image") : ext.substr(1)) + " sequence " +
                              std::to_string(scan->first) + "-" + std::to_string(scan->last);
    if (!scan->missing.empty())
        seq->m_info.description += " (" + std::to_string(scan->missing.size()) + " missing, first " +
                                   std::to_string(scan->missing.front()) + ")";
    seq->m_id = mediaIdentity(pattern->pathOf(scan->first)) + "|seq:" + patternPath + ":" +
                std::to_string(scan->first) + "-" + std::to_string(scan->last);
    return seq;
}

Expected<Image> ImageSequence::read(int index) {
    if (index < 0 || index >= m_info.frameCount)
        return Error::badInput(quoted(m_shown) + ": frame " + std::to_string(index) + " is out of range (0-" +
                               std::to_string(m_info.frameCount - 1) + ").");
    int number = m_scan.first + index;
    std::string path = m_pattern.pathOf(number);
    if (std::binary_search(m_scan.missing.begin(), m_scan.missing.end(), number))
        return Error::badInput(quoted(path) + ": this frame of the sequence is missing.");
    auto img = readImage(path, m_limits);
    if (!img) return img.error();
    if (img->width() != m_info.width || img->height() != m_info.height || img->channels() != m_info.channels)
        return Error::badInput(quoted(path) + ": is " + std::to_string(img->width()) + "x" +
                               std::to_string(img->height()) + "x" + std::to_string(img->channels()) +
                               ", unlike the sequence's first frame (" + std::to_string(m_info.width) + "x" +
                               std::to_string(m_info.height) + "x" + std::to_string(m_info.channels) + ").");
    if (img->type() != m_info.type) return Image(convert(img->view(), m_info.type));
    return img;
}

}  // namespace tl
