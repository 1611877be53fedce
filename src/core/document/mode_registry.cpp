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
