#include "shutter/presets.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "core/install_layout.h"

namespace tl::shutter {

namespace fs = std::filesystem;

std::string presetFolder() {
    if (const char* env = std::getenv("TL_RESOURCE_DIR"); env && *env) return (fs::path(env) / "shutters").string();
    if (std::string installed = installedDataDir("resources"); !installed.empty())
        return (fs::path(installed) / "shutters").string();
    return (fs::path(TL_RESOURCE_DIR) / "shutters").string();
}

namespace {
Expected<Preset> readPreset(const fs::path& file) {
    std::ifstream in(file);
    if (!in) return Error::badInput(quoted(file.string()) + ": could not be read.");
    nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
    if (j.is_discarded() || !j.is_object()) return Error::badInput(quoted(file.string()) + ": is not a JSON object.");
    Preset p;
    auto str = [&](const char* k) { return j.contains(k) && j[k].is_string() ? j[k].get<std::string>() : std::string(); };
    p.name = str("name");
    p.label = str("label");
    p.description = str("description");
    p.generator = str("generator");
    if (p.name.empty() || p.generator.empty())
        return Error::badInput(quoted(file.string()) + ": needs a \"name\" and a \"generator\".");
    if (j.contains("params")) p.params = j["params"];
    if (j.contains("setup")) p.setup = j["setup"];
    return p;
}
}  // namespace

Expected<std::vector<Preset>> listPresets(const std::string& folder) {
    std::vector<Preset> out;
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(folder, ec)) {
        if (e.path().extension() != ".json") continue;
        auto p = readPreset(e.path());
        if (!p) return p.error();
        out.push_back(std::move(*p));
    }
    if (ec) return Error::badInput(quoted(folder) + ": the preset folder could not be read (" + ec.message() + ").");
    std::sort(out.begin(), out.end(), [](const Preset& a, const Preset& b) { return a.name < b.name; });
    return out;
}

Expected<Preset> findPreset(const std::string& name, const std::string& folder) {
    auto all = listPresets(folder);
    if (!all) return all.error();
    for (auto& p : *all)
        if (p.name == name) return p;
    std::string names;
    for (auto& p : *all) names += (names.empty() ? "" : ", ") + p.name;
    return Error::badInput("there is no shutter preset \"" + name + "\" (presets: " + names + ").");
}

namespace {
double num(const nlohmann::json& p, const char* k, double dflt) {
    return p.contains(k) && p[k].is_number() ? p[k].get<double>() : dflt;
}
}  // namespace

Expected<temporal::ShutterFunction> generateShutter(const Preset& p, int W) {
    if (W < 1) return Error::badInput("a shutter window must hold at least one frame.");
    temporal::ShutterFunction s;
    s.weights.assign(static_cast<std::size_t>(W), 0.f);
    auto& w = s.weights;
    const auto& q = p.params;
    const std::string bad = "shutter preset \"" + p.name + "\": ";
    if (p.generator == "delta") {
        int k = 0;
        if (q.contains("offset") && q["offset"].is_string()) {
            std::string o = q["offset"];
            if (o == "first") k = 0;
            else if (o == "middle") k = (W - 1) / 2;
            else if (o == "last") k = W - 1;
            else return Error::badInput(bad + "offset must be a frame or \"first\", \"middle\", \"last\".");
        } else {
            k = static_cast<int>(num(q, "offset", 0));
        }
        if (k < 0 || k >= W) return Error::badInput(bad + "offset " + std::to_string(k) + " is outside the window of " + std::to_string(W) + ".");
        w[static_cast<std::size_t>(k)] = 1.f;
    } else if (p.generator == "box" || p.generator == "angle") {
        int n = W;
        if (p.generator == "angle") n = static_cast<int>(std::lround(W * num(q, "degrees", 360) / 360.0));
        else if (q.contains("frames")) n = static_cast<int>(num(q, "frames", W));
        else if (q.contains("fraction")) n = static_cast<int>(std::ceil(W * num(q, "fraction", 1.0) - 1e-9));
        n = std::clamp(n, 1, W);
        std::fill(w.begin(), w.begin() + n, 1.f);
    } else if (p.generator == "ramp") {
        bool open = !(q.contains("direction") && q["direction"] == "close");
        for (int k = 0; k < W; ++k) {
            float r = static_cast<float>(k + 1) / static_cast<float>(W);
            w[static_cast<std::size_t>(open ? k : W - 1 - k)] = r;
        }
    } else if (p.generator == "triangle") {
        for (int k = 0; k < W; ++k) {
            double x = (k + 0.5) / W;
            w[static_cast<std::size_t>(k)] = static_cast<float>(1.0 - std::abs(2.0 * x - 1.0));
        }
    } else if (p.generator == "stutter" || p.generator == "echo" || p.generator == "strobe") {
        int period = std::max(1, static_cast<int>(num(q, "period", 4)));
        double decay = num(q, "decay", 0.5);
        int open = std::clamp(static_cast<int>(num(q, "open", 1)), 1, period);
        for (int k = 0; k < W; ++k) {
            if (p.generator == "strobe") {
                if (k % period < open) w[static_cast<std::size_t>(k)] = 1.f;
            } else if (k % period == 0) {
                w[static_cast<std::size_t>(k)] =
                    p.generator == "echo" ? static_cast<float>(std::pow(std::clamp(decay, 0.0, 1.0), k / period)) : 1.f;
            }
        }
    } else if (p.generator == "setup") {
        return Error::badInput(bad + "is a set-up (a default shutter and shutters with their scribbles), not one shutter's "
                                     "weights: apply it to a whole document (`timelight shutter setup " + p.name + " CLIP -o PROJECT.json`).");
    } else {
        return Error::badInput(bad + "unknown generator \"" + p.generator + "\".");
    }
    return s;
}

Expected<nlohmann::json> presetSetup(const Preset& p, int width, int height, int window) {
    const std::string name = "shutter preset \"" + p.name + "\"";
    if (p.generator != "setup")
        return Error::badInput(name + " is one shutter's weights (generator \"" + p.generator +
                               "\"), not a set-up: name it in a shutter's \"preset\".");
    if (width < 1 || height < 1) return Error::badInput(name + ": a set-up needs a frame of at least 1 × 1 pixels.");
    if (window < 1) return Error::badInput(name + ": a shutter window must hold at least one frame.");
    if (!p.setup.is_object()) return Error::badInput(name + ": \"setup\" must be an object with \"default_shutter\" and \"shutters\".");
    for (const auto& [key, value] : p.setup.items())
        if (key != "default_shutter" && key != "shutters")
            return Error::badInput(name + ": setup." + key + " is not a set-up field (\"default_shutter\", \"shutters\").");
    if (!p.setup.contains("default_shutter") || !p.setup["default_shutter"].is_object())
        return Error::badInput(name + ": setup.default_shutter must be a shutter (an object).");
    if (p.setup.contains("shutters") && !p.setup["shutters"].is_array())
        return Error::badInput(name + ": setup.shutters must be a list of shutters.");
    nlohmann::json out = p.setup;
    const double W = width, H = height;
    // A point [u, v] in fractions of the frame → pixels [u·w, v·h]; so is a key's position offset.
    auto toPixels = [&](nlohmann::json& pt, const std::string& at) -> Status {
        if (!pt.is_array() || pt.size() != 2 || !pt[0].is_number() || !pt[1].is_number())
            return Error::badInput(name + ": " + at + " must be a pair [u, v] of fractions of the frame.");
        const double u = pt[0].get<double>(), v = pt[1].get<double>();
        if (!std::isfinite(u) || !std::isfinite(v) || std::abs(u) > 4 || std::abs(v) > 4)
            return Error::badInput(name + ": " + at + " is " + pt.dump() + "; fractions of the frame lie within ±4.");
        pt = {u * W, v * H};
        return {};
    };
    auto fill = [&](nlohmann::json& shutter, const std::string& at, bool isDefault) -> Status {
        if (!shutter.is_object()) return Error::badInput(name + ": " + at + " must be a shutter (an object).");
        if (shutter.contains("preset") && !shutter.contains("weights")) {
            if (!shutter["preset"].is_string()) return Error::badInput(name + ": " + at + ".preset must be a preset's name.");
            auto pre = findPreset(shutter["preset"].get<std::string>());
            if (!pre) return Error::badInput(name + ": " + at + ".preset: " + pre.error().message);
            if (pre->generator == "setup")
                return Error::badInput(name + ": " + at + ".preset names the set-up \"" + pre->name + "\", not a shutter.");
            auto s = generateShutter(*pre, window);
            if (!s) return s.error();
            shutter["weights"] = s->weights;
        }
        if (!shutter.contains("annotations")) return {};
        if (isDefault) return Error::badInput(name + ": " + at + " has annotations; the default shutter applies away from them.");
        auto& an = shutter["annotations"];
        if (!an.is_array()) return Error::badInput(name + ": " + at + ".annotations must be a list.");
        for (std::size_t a = 0; a < an.size(); ++a) {
            const std::string aat = at + ".annotations[" + std::to_string(a) + "]";
            if (!an[a].is_object() || !an[a].contains("keys") || !an[a]["keys"].is_array())
                return Error::badInput(name + ": " + aat + " must be an annotation with \"keys\".");
            auto& keys = an[a]["keys"];
            for (std::size_t k = 0; k < keys.size(); ++k) {
                const std::string kat = aat + ".keys[" + std::to_string(k) + "]";
                if (!keys[k].is_object()) return Error::badInput(name + ": " + kat + " must be a key (an object).");
                if (keys[k].contains("points")) {
                    auto& pts = keys[k]["points"];
                    if (!pts.is_array()) return Error::badInput(name + ": " + kat + ".points must be a list of points.");
                    for (std::size_t i = 0; i < pts.size(); ++i)
                        if (Status st = toPixels(pts[i], kat + ".points[" + std::to_string(i) + "]"); !st) return st;
                }
                if (keys[k].contains("position"))
                    if (Status st = toPixels(keys[k]["position"], kat + ".position"); !st) return st;
            }
        }
        return {};
    };
    if (Status s = fill(out["default_shutter"], "setup.default_shutter", true); !s) return s.error();
    if (out.contains("shutters"))
        for (std::size_t i = 0; i < out["shutters"].size(); ++i)
            if (Status st = fill(out["shutters"][i], "setup.shutters[" + std::to_string(i) + "]", false); !st) return st.error();
    return out;
}

Status applySetup(nlohmann::json& fields, const Preset& p, int width, int height) {
    if (!fields.is_object()) return Error::badInput("a set-up applies to a shutter document's fields (an object).");
    int window = 16;  // the document's default
    if (fields.contains("window")) {
        if (!fields["window"].is_number_integer() || fields["window"].get<int>() < 1)
            return Error::badInput("the document's \"window\" must be a whole number of frames ≥ 1 to apply a set-up.");
        window = fields["window"].get<int>();
    }
    auto setup = presetSetup(p, width, height, window);
    if (!setup) return setup.error();
    fields["default_shutter"] = (*setup)["default_shutter"];
    fields["shutters"] = setup->contains("shutters") ? (*setup)["shutters"] : nlohmann::json::array();
    return {};
}

}  // namespace tl::shutter
