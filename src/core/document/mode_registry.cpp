#include "core/document/mode_registry.h"

#include <algorithm>
#include <map>
#include <mutex>
#include <regex>

namespace tl {

namespace {
std::map<std::string, ModeInfo>& modes() {
    static std::map<std::string, ModeInfo> m;
    return m;
}
std::mutex& modesMutex() {
    static std::mutex m;
    return m;
}
}  // namespace

void registerMode(ModeInfo mode) {
    std::lock_guard lock(modesMutex());
    std::string name = mode.name;
    modes()[name] = std::move(mode);
}

const ModeInfo* findMode(const std::string& name) {
    std::lock_guard lock(modesMutex());
    auto it = modes().find(name);
    return it == modes().end() ? nullptr : &it->second;
}

std::vector<const ModeInfo*> registeredModes() {
    std::lock_guard lock(modesMutex());
    std::vector<const ModeInfo*> out;
    for (auto& [n, m] : modes()) out.push_back(&m);
    return out;
}

Expected<FrameRange> outputFrameRange(const RenderJob& job, bool stillOutput, int outputCount, int stillFrame,
                                      const std::string& stillPointer) {
    if (stillOutput) {
        if (stillFrame < 0 || stillFrame >= outputCount)
            return job.document.at(stillPointer).error("is " + std::to_string(stillFrame) + "; the render has " +
                                                       std::to_string(outputCount) + " output frames.");
        return FrameRange{stillFrame, stillFrame};
    }
    FrameRange range{0, outputCount - 1};
    if (job.options.frames) {
        range = *job.options.frames;
        if (range.first >= outputCount)
            return Error::usage("--frames " + std::to_string(range.first) + "-" + std::to_string(range.last) +
                                ": the render has output frames 0-" + std::to_string(outputCount - 1) + ".");
        range.last = std::min(range.last, outputCount - 1);
    }
    return range;
}

std::optional<FrameRange> parseFrameRange(const std::string& text) {
    static const std::regex re("^([0-9]{1,9})(-([0-9]{1,9}))?$");
    std::smatch m;
    if (!std::regex_match(text, m, re)) return std::nullopt;
    FrameRange r;
    r.first = std::stoi(m[1].str());
    r.last = m[3].matched ? std::stoi(m[3].str()) : r.first;
    if (r.last < r.first) return std::nullopt;
    return r;
}

}  // namespace tl
