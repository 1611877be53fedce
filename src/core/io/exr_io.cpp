#include "core/io/exr_io.h"

#include "core/io/damaged_header.h"

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfIO.h>
#include <ImfInputFile.h>
#include <ImfOutputFile.h>
#include <ImfPartType.h>
#include <ImfThreading.h>
#include <openexr.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <exception>
#include <map>

namespace tl::exr {

namespace {

const std::map<std::string, Imf::Compression>& compressions() {
    static const std::map<std::string, Imf::Compression> names = {
        {"none", Imf::NO_COMPRESSION},       {"rle", Imf::RLE_COMPRESSION},   {"zips", Imf::ZIPS_COMPRESSION},
        {"zip", Imf::ZIP_COMPRESSION},       {"piz", Imf::PIZ_COMPRESSION},   {"pxr24", Imf::PXR24_COMPRESSION},
        {"b44", Imf::B44_COMPRESSION},       {"b44a", Imf::B44A_COMPRESSION}, {"dwaa", Imf::DWAA_COMPRESSION},
        {"dwab", Imf::DWAB_COMPRESSION}};
    return names;
}

/// The channel names read, in memory order, or empty when the file holds another set.
std::vector<std::string> layoutOf(const Imf::ChannelList& list, PixelType* type) {
    std::vector<std::string> names;
    bool anyFloat = false;
    for (auto it = list.begin(); it != list.end(); ++it) {
        if (it.channel().type == Imf::UINT) return {};
        if (it.channel().xSampling != 1 || it.channel().ySampling != 1) return {};
        anyFloat = anyFloat || it.channel().type == Imf::FLOAT;
        names.emplace_back(it.name());
    }
    *type = anyFloat ? PixelType::Float : PixelType::Half;
    std::sort(names.begin(), names.end());
    if (names == std::vector<std::string>{"Y"}) return {"Y"};
    if (names == std::vector<std::string>{"B", "G", "R"}) return {"R", "G", "B"};
    if (names == std::vector<std::string>{"A", "B", "G", "R"}) return {"R", "G", "B", "A"};
    return {};
}

/// Writes into memory, seeking back as OpenEXR does for its line offsets.
class MemoryStream : public Imf::OStream {
public:
    explicit MemoryStream(std::vector<unsigned char>& out) : Imf::OStream("memory"), m_out(out) {}
    void write(const char c[], int n) override {
        const std::size_t end = m_pos + static_cast<std::size_t>(n);
        if (end > m_out.size()) m_out.resize(end);
        std::memcpy(m_out.data() + m_pos, c, static_cast<std::size_t>(n));
        m_pos = end;
    }
    uint64_t tellp() override { return m_pos; }
    void seekp(uint64_t pos) override { m_pos = pos; }

private:
    std::vector<unsigned char>& m_out;
    std::size_t m_pos = 0;
};

std::string notReadable(const std::string& path, const char* why) {
    return quoted(path) + ": not a readable image (" + why + ").";
}

/// The header read first by OpenEXR's core library, which checks every attribute's size against
/// the file and reports what it finds wrong instead of allocating it: the C++ library allocates
/// what an attribute claims before reading it (1.7 GB for a 1 KB file, found by the
/// image_reader fuzz target), and its readers of some types ignore the stated size, so no walk
/// of the sizes alone stays in step with it. Any complaint is an error, also one the core only
/// reports (an attribute's bad size) before going on.
Status checkHeader(const std::string& path) {
    std::string complaint;
    exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
    init.user_data = &complaint;
    init.error_handler_fn = [](exr_const_context_t ctxt, exr_result_t, const char* message) {
        void* user = nullptr;
        if (exr_get_user_data(ctxt, &user) == EXR_ERR_SUCCESS && user && static_cast<std::string*>(user)->empty())
            *static_cast<std::string*>(user) = message ? message : "";
    };
    exr_context_t ctxt = nullptr;
    const exr_result_t r = exr_start_read(&ctxt, path.c_str(), &init);
    if (ctxt) exr_finish(&ctxt);
    if (r == EXR_ERR_SUCCESS && complaint.empty()) return {};
    return damagedHeader(path, complaint.empty() ? exr_get_default_error_message(r) : complaint);
}

}  // namespace

bool hasSignature(const std::string& path) {
    std::FILE* f = std::fopen(path.c_str(), "rb");
    if (!f) return false;
    unsigned char magic[4] = {};
    const bool ok = std::fread(magic, 1, 4, f) == 4 && magic[0] == 0x76 && magic[1] == 0x2f && magic[2] == 0x31 &&
                    magic[3] == 0x01;
    std::fclose(f);
    return ok;
}

bool isCompressionName(const std::string& name) { return compressions().count(name) != 0; }

void setThreads(int n) { Imf::setGlobalThreadCount(n > 1 ? n : 0); }

std::optional<Expected<ImageSpec>> readSpec(const std::string& path) {
    if (Status s = checkHeader(path); !s) return Expected<ImageSpec>(s.error());
    try {
        Imf::InputFile file(path.c_str());
        PixelType type{};
        auto layout = layoutOf(file.header().channels(), &type);
        if (layout.empty()) return std::nullopt;
        const Imath::Box2i dw = file.header().dataWindow();
        return Expected<ImageSpec>(ImageSpec{dw.max.x - dw.min.x + 1, dw.max.y - dw.min.y + 1,
                                             static_cast<int>(layout.size()), type});
    } catch (const std::exception& e) {
        return Expected<ImageSpec>(Error::badInput(notReadable(path, e.what())));
    }
}

std::optional<Expected<Image>> read(const std::string& path, const ReadLimits& limits) {
    if (Status s = checkHeader(path); !s) return Expected<Image>(s.error());
    std::unique_ptr<Imf::InputFile> file;
    try {
        file = std::make_unique<Imf::InputFile>(path.c_str());
    } catch (const std::exception& e) {
        return Expected<Image>(Error::badInput(notReadable(path, e.what())));
    }
    PixelType type{};
    auto layout = layoutOf(file->header().channels(), &type);
    if (layout.empty() || (file->header().hasType() && file->header().type() != Imf::SCANLINEIMAGE &&
                               file->header().type() != Imf::TILEDIMAGE))
        return std::nullopt;
    const Imath::Box2i dw = file->header().dataWindow();
    const long long w = static_cast<long long>(dw.max.x) - dw.min.x + 1, h = static_cast<long long>(dw.max.y) - dw.min.y + 1;
    if (w <= 0 || h <= 0) return Expected<Image>(Error::badInput(quoted(path) + ": the image has no pixels or is a volume."));
    if (std::uint64_t(w) * std::uint64_t(h) > limits.maxPixels)
        return Expected<Image>(Error::badInput(quoted(path) + ": the header claims " + std::to_string(w) + "x" +
                                               std::to_string(h) + " pixels, over the limit of " +
                                               std::to_string(limits.maxPixels) + " pixels."));
    Image img = Image::uninitialized(ImageSpec{int(w), int(h), static_cast<int>(layout.size()), type});
    ImageView v = img.view();
    const Imf::PixelType slice = type == PixelType::Float ? Imf::FLOAT : Imf::HALF;
    const std::size_t sample = bytesPerSample(type);
    Imf::FrameBuffer fb;
    for (std::size_t c = 0; c < layout.size(); ++c)
        fb.insert(layout[c], Imf::Slice::Make(slice, v.data() + c * sample, dw, sample * layout.size(), v.stride()));
    try {
        file->setFrameBuffer(fb);
        file->readPixels(dw.min.y, dw.max.y);
    } catch (const std::exception& e) {
        return Expected<Image>(
            Error::badInput(quoted(path) + ": the image data is damaged or truncated (" + e.what() + ")."));
    }
    img.alphaAssociated = layout.size() == 4;
    return Expected<Image>(std::move(img));
}

std::optional<Expected<std::vector<unsigned char>>> encode(ConstImageView image, const std::string& compression,
                                                           const std::string& path) {
    static const std::array<std::vector<const char*>, 5> kNames = {
        std::vector<const char*>{}, {"Y"}, {}, {"R", "G", "B"}, {"R", "G", "B", "A"}};
    const auto& names = kNames[static_cast<std::size_t>(std::clamp(image.channels(), 0, 4))];
    if (names.empty() || (image.type() != PixelType::Half && image.type() != PixelType::Float)) return std::nullopt;
    auto comp = compressions().find(compression);
    if (comp == compressions().end())
        return Expected<std::vector<unsigned char>>(
            Error::usage(quoted(path) + ": unknown EXR compression '" + compression + "'."));
    std::vector<unsigned char> out;
    try {
        Imf::Header header(image.width(), image.height());
        header.compression() = comp->second;
        const Imf::PixelType type = image.type() == PixelType::Float ? Imf::FLOAT : Imf::HALF;
        for (const char* n : names) header.channels().insert(n, Imf::Channel(type));
        const std::size_t sample = bytesPerSample(image.type());
        Imf::FrameBuffer fb;
        for (std::size_t c = 0; c < names.size(); ++c)
            fb.insert(names[c], Imf::Slice(type, const_cast<char*>(reinterpret_cast<const char*>(image.data())) + c * sample,
                                           sample * names.size(), image.stride()));
        MemoryStream stream(out);
        Imf::OutputFile file(stream, header);
        file.setFrameBuffer(fb);
        file.writePixels(image.height());
    } catch (const std::exception& e) {
        return Expected<std::vector<unsigned char>>(Error::internal(quoted(path) + ": EXR encoding failed (" + e.what() + ")."));
    }
    return Expected<std::vector<unsigned char>>(std::move(out));
}

}  // namespace tl::exr
