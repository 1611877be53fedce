#include "core/document/mode_registry.h"

#include <algorithm>
#include <map>
#include <mutex>
#include <regex>
#include <set>

#include <sys/stat.h>

#include "core/document/pointer_text.h"
#include "core/io/sequence.h"

namespace tl {

namespace fs = std::filesystem;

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

namespace {

struct InputFile {
    std::string path;
    std::string pointer;
};

using FileId = std::pair<dev_t, ino_t>;

std::optional<FileId> fileId(const std::string& path) {
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) return std::nullopt;
    return FileId{st.st_dev, st.st_ino};
}

/// The existing files of a sequence pattern (or of a plain path: itself).
std::vector<std::string> filesOf(const std::string& path) {
    auto pattern = parseSequencePattern(path);
    if (!pattern) return {path};
    std::vector<std::string> files;
    const fs::path dir = fs::path(pattern->prefix + "0").parent_path();
    std::error_code ec;
    for (fs::directory_iterator it(dir.empty() ? fs::path(".") : dir, ec), end; !ec && it != end; it.increment(ec)) {
        const std::string p = dir.empty() ? it->path().filename().string() : (dir / it->path().filename()).string();
        if (pattern->numberOf(p)) files.push_back(p);
    }
    return files;
}

void collectInputs(const LoadedDocument& doc, const nlohmann::json& j, const std::string& pointer,
                   std::vector<InputFile>& out) {
    if (j.is_object()) {
        for (auto it = j.begin(); it != j.end(); ++it) {
            const std::string here = pointer + "/" + it.key();
            if (it.key() == "path" && it->is_string()) {
                for (const std::string& f : filesOf(doc.resolve(it->get<std::string>()))) out.push_back({f, here});
            } else if (it.key() == "bundle" && it->is_string()) {
                std::error_code ec;
                for (fs::recursive_directory_iterator d(doc.resolve(it->get<std::string>()), ec), end; !ec && d != end;
                     d.increment(ec))
                    out.push_back({d->path().string(), here});
            } else {
                collectInputs(doc, *it, here, out);
            }
        }
    } else if (j.is_array()) {
        for (std::size_t i = 0; i < j.size(); ++i) collectInputs(doc, j[i], pointer + "/" + std::to_string(i), out);
    }
}

}  // namespace

Status checkOutputSparesInputs(const LoadedDocument& doc, const std::string& output) {
    std::vector<InputFile> inputs{{doc.path, ""}};
    collectInputs(doc, doc.root, "", inputs);
    std::map<FileId, const InputFile*> byId;
    for (const InputFile& f : inputs)
        if (auto id = fileId(f.path)) byId.emplace(*id, &f);
    for (const std::string& target : filesOf(output)) {
        auto id = fileId(target);
        if (!id) continue;
        auto hit = byId.find(*id);
        if (hit == byId.end()) continue;
        const InputFile& in = *hit->second;
        const std::string what = in.pointer.empty() ? "the project file itself"
                                                    : "an input of " + quoted(doc.path) + " (" + pointerInMessage(in.pointer) + ")";
        return Error::badInput(quoted(output) + ": would overwrite " + quoted(target) + ", " + what +
                               "; choose another output.");
    }
    return {};
}

}  // namespace tl
