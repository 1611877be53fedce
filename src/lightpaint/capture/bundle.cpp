#include "lightpaint/capture/bundle.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <climits>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "core/cache/frame_cache.h"
#include "core/io/atomic_file.h"
#include "core/io/image_io.h"

namespace tl::lightpaint {

namespace fs = std::filesystem;

CaptureBundle::~CaptureBundle() {
    for (Mapping& m : m_maps)
        if (m.data) munmap(m.data, m.bytes);
    if (!m_cacheId.empty()) FrameCache::global().erase(m_cacheId);
}

Expected<Image> CaptureBundle::decode(int i) const {
    Image out = Image::uninitialized({m_width, m_height, 3, PixelType::Half});
    const Mapping& m = m_maps[i];
    const std::span<const std::uint8_t> file(static_cast<const std::uint8_t*>(m.data), m.bytes);
    if (Status s = decodeLightImage(file, m_layouts[i], out.view(), (m_folder / m_lights[i].file).string()); !s)
        return s.error();
    return out;
}

Expected<LightImage> CaptureBundle::light(int i) const {
    const ImageSpec spec{m_width, m_height, 3, PixelType::Half};
    if (m_version == kRawBundleVersion) {
        const Mapping& m = m_maps[i];
        return LightImage{{spec, static_cast<const std::byte*>(m.data), spec.rowBytes()}, nullptr};
    }
    auto got = FrameCache::global().getOrLoad(m_cacheId, i, [&] { return decode(i); });
    if (!got) return got.error();
    return LightImage{(*got)->view(), *got};
}

int CaptureBundle::lightsToHoldAtOnce() const {
    if (m_version == kRawBundleVersion) return INT_MAX;
    const std::size_t image = Image::uninitialized({m_width, m_height, 3, PixelType::Half}).byteSize();
    return static_cast<int>(std::clamp<std::size_t>(FrameCache::global().budget() / 2 / std::max<std::size_t>(1, image), 1, INT_MAX));
}

std::string lightFileName(int index, LightStorage storage) {
    char name[32];
    std::snprintf(name, sizeof name, "L/%06d.%s", index, storage == LightStorage::Raw ? "half" : "tll");
    return name;
}

Status writeLightFile(const fs::path& path, ConstImageView rgb, LightStorage storage) {
    std::FILE* f = std::fopen(path.c_str(), "wb");
    if (!f) return Error::badInput(quoted(path.string()) + ": cannot create the lighting image file.");
    if (storage == LightStorage::Compressed) {
        const std::vector<std::uint8_t> bytes = encodeLightImage(rgb);
        bool ok = std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size();
        ok = closeSynced(f) && ok;
        if (!ok) return Error::badInput(quoted(path.string()) + ": could not write the lighting image (disk full?).");
        return {};
    }
    std::vector<half> row(static_cast<std::size_t>(rgb.width()) * 3);
    bool ok = true;
    for (int y = 0; y < rgb.height() && ok; ++y) {
        if (rgb.type() == PixelType::Half) {
            std::memcpy(row.data(), rgb.row<half>(y), row.size() * sizeof(half));
        } else {
            const float* s = rgb.row<float>(y);
            for (std::size_t i = 0; i < row.size(); ++i) row[i] = half(s[i]);
        }
        ok = std::fwrite(row.data(), sizeof(half), row.size(), f) == row.size();
    }
    ok = closeSynced(f) && ok;
    if (!ok) return Error::badInput(quoted(path.string()) + ": could not write the lighting image (disk full?).");
    return {};
}

nlohmann::json bundleManifest(LightStorage storage, int width, int height, const Linearization& lin,
                              const std::vector<CaptureLayer>& layers, const std::vector<CapturedLight>& lights,
                              const nlohmann::json& params, const std::vector<PreparationProblem>& problems) {
    nlohmann::json j;
    j["format"] = kBundleFormat;
    j["version"] = storage == LightStorage::Raw ? kRawBundleVersion : kBundleVersion;
    j["width"] = width;
    j["height"] = height;
    j["linearization"] = writeFields(lin);
    j["layers"] = nlohmann::json::array();
    for (const CaptureLayer& l : layers)
        j["layers"].push_back({{"video", l.video}, {"frames", l.frames}, {"fps", l.fps},
                               {"ambient_frames", l.ambientFrames}, {"ambient", l.ambient}});
    j["lights"] = nlohmann::json::array();
    for (const CapturedLight& l : lights)
        j["lights"].push_back({{"file", l.file}, {"x", l.position.x}, {"y", l.position.y}, {"size", l.size},
                               {"pass", l.pass}, {"person", l.person == Side::Left ? "left" : "right"},
                               {"layer", l.layer}, {"first_frame", l.firstFrame}, {"frame_count", l.frameCount},
                               {"occluded", l.occluded}});
    j["params"] = params;
    j["problems"] = nlohmann::json::array();
    for (const PreparationProblem& p : problems)
        j["problems"].push_back({{"kind", p.kind}, {"message", p.message}, {"layer", p.layer}, {"frames", p.frames}});
    return j;
}

Expected<std::shared_ptr<CaptureBundle>> CaptureBundle::open(const fs::path& folder) {
    const fs::path manifest = folder / "bundle.json";
    std::ifstream in(manifest);
    if (!in)
        return Error::badInput(quoted(folder.string()) + ": not a capture bundle (no bundle.json); run `timelight lightpaint prepare`.");
    nlohmann::json j;
    try {
        j = nlohmann::json::parse(in);
    } catch (const std::exception& e) {
        return Error::badInput(quoted(manifest.string()) + ": unreadable (" + e.what() + ").");
    }
    const std::string where = quoted(manifest.string());
    if (!j.is_object() || j.value("format", std::string()) != kBundleFormat)
        return Error::badInput(where + " is not a timelight light-painting capture bundle.");
    const int version = j.value("version", 0);
    if (version != kBundleVersion && version != kRawBundleVersion)
        return Error::badInput(where + " is a capture bundle of version " + std::to_string(version) +
                               "; this timelight reads versions " + std::to_string(kRawBundleVersion) + "–" +
                               std::to_string(kBundleVersion) + ": run `timelight lightpaint prepare` again on the capture video.");
    std::shared_ptr<CaptureBundle> b(new CaptureBundle());
    b->m_folder = folder;
    b->m_version = version;
    try {
        b->m_width = j.at("width").get<int>();
        b->m_height = j.at("height").get<int>();
        if (Status s = readFields(j.at("linearization"), b->m_lin, {manifest.string(), "/linearization"}); !s)
            return s.error();
        for (const auto& l : j.at("layers"))
            b->m_layers.push_back({l.at("video").get<std::string>(), l.at("frames").get<int>(), l.at("fps").get<double>(),
                                   l.at("ambient_frames").get<int>(), l.at("ambient").get<std::string>()});
        for (const auto& l : j.at("lights")) {
            CapturedLight c;
            c.file = l.at("file").get<std::string>();
            c.position = {l.at("x").get<float>(), l.at("y").get<float>()};
            c.size = l.at("size").get<float>();
            c.pass = l.at("pass").get<int>();
            c.person = l.at("person").get<std::string>() == "right" ? Side::Right : Side::Left;
            c.layer = l.at("layer").get<int>();
            c.firstFrame = l.at("first_frame").get<int>();
            c.frameCount = l.at("frame_count").get<int>();
            c.occluded = l.at("occluded").get<bool>();
            b->m_lights.push_back(c);
        }
        for (const auto& p : j.value("problems", nlohmann::json::array()))
            b->m_problems.push_back({p.at("kind").get<std::string>(), p.at("message").get<std::string>(), p.at("layer").get<int>(),
                                     p.at("frames").get<std::vector<int>>()});
    } catch (const std::exception& e) {
        return Error::badInput(where + " is damaged (" + e.what() + "); run `timelight lightpaint prepare` again.");
    }
    if (b->m_layers.empty() || b->m_width <= 0 || b->m_height <= 0)
        return Error::badInput(where + " describes no capture; run `timelight lightpaint prepare` again.");
    // The manifest names files inside the bundle folder ("L/000003.half"): an absolute name or
    // one with ".." would read outside it.
    auto plain = [](const std::string& n) {
        const fs::path p(n);
        if (n.empty() || p.is_absolute()) return false;
        for (const fs::path& part : p)
            if (part == "..") return false;
        return true;
    };
    for (const auto& l : b->m_layers)
        if (!plain(l.ambient))
            return Error::badInput(where + " names a file outside its folder; run `timelight lightpaint prepare` again.");
    for (const auto& l : b->m_lights)
        if (!plain(l.file))
            return Error::badInput(where + " names a file outside its folder; run `timelight lightpaint prepare` again.");
    auto amb = readImage((folder / b->m_layers[0].ambient).string());
    if (!amb) return amb.error();
    if (amb->width() != b->m_width || amb->height() != b->m_height || amb->channels() != 3)
        return Error::badInput(quoted((folder / b->m_layers[0].ambient).string()) + " does not match the bundle's size.");
    b->m_ambient = convert(amb->view(), PixelType::Float);
    const std::size_t rawBytes = static_cast<std::size_t>(b->m_width) * b->m_height * 3 * sizeof(half);
    b->m_maps.resize(b->m_lights.size());
    if (version == kBundleVersion) b->m_layouts.resize(b->m_lights.size());
    for (std::size_t i = 0; i < b->m_lights.size(); ++i) {
        const fs::path p = folder / b->m_lights[i].file;
        // Non-blocking: a FIFO in the bundle must not stall the open; it fails the S_ISREG test.
        const int fd = ::open(p.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
        if (fd < 0) return Error::badInput(quoted(p.string()) + ": a lighting image of the bundle is missing.");
        struct stat st {};
        if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
            ::close(fd);
            return Error::badInput(quoted(p.string()) + ": a lighting image of the bundle is not a regular file.");
        }
        const auto bytes = static_cast<std::size_t>(st.st_size);
        if (version == kRawBundleVersion && bytes != rawBytes) {
            ::close(fd);
            return Error::badInput(quoted(p.string()) + ": the lighting image has " + std::to_string(st.st_size) +
                                   " bytes; the bundle says " + std::to_string(rawBytes) + ".");
        }
        if (bytes == 0) {
            ::close(fd);
            return Error::badInput(quoted(p.string()) + ": the lighting image is empty; run `timelight lightpaint prepare` again.");
        }
        void* data = mmap(nullptr, bytes, PROT_READ, MAP_SHARED, fd, 0);
        ::close(fd);
        if (data == MAP_FAILED) return Error::internal(quoted(p.string()) + ": mmap failed.");
        b->m_maps[i] = {data, bytes};
        if (version == kBundleVersion) {
            auto layout = readLightLayout({static_cast<const std::uint8_t*>(data), bytes}, b->m_width, b->m_height, p.string());
            if (!layout) return layout.error();
            b->m_layouts[i] = std::move(*layout);
        }
    }
    if (version == kBundleVersion) {
        // One id per opened bundle: a bundle prepared again in the same folder is not served the
        // images decoded from the one before.
        static std::atomic<std::uint64_t> serial{0};
        b->m_cacheId = "lightpaint-lighting#" + std::to_string(++serial) + ":" + folder.string();
    }
    return b;
}

}  // namespace tl::lightpaint
