#include "shutter/full_exposure.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "core/cache/disk_cache.h"
#include "core/color/transfer.h"
#include "core/io/frame_source.h"
#include "core/io/image_io.h"
#include "vision/flow.h"
#include "vision/interpolate.h"

namespace tl::shutter {

namespace fs = std::filesystem;

int inBetweenFrames(const FullExposure& f) {
    if (f.fullyExposed) return 0;
    if (f.inBetween) return *f.inBetween;
    return std::max(0, static_cast<int>(std::ceil(360.0 / f.shutterAngle - 1e-9)) - 1);
}

std::string fullExposureWarning(const FullExposure& f) {
    if (f.fullyExposed || f.shutterAngle < 180.0) return {};
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "the source was shot at a %.0f° shutter: its frames already hold motion blur over %.0f %% of each "
                  "interval, which in-between frames cannot remove (their exposures overlap); shutters shorter than "
                  "that blur stay blurred.",
                  f.shutterAngle, f.shutterAngle / 3.6);
    return buf;
}

Expected<PreparedClip> prepareFullExposure(const LoadedDocument& doc, const ShutterDocument& d, bool noPrepare,
                                           bool quiet, Progress& progress) {
    const std::string input = doc.resolve(d.input.path);
    auto src = openFrameSource(input);
    if (!src) return src.error();
    const SourceInfo info = (*src)->info();
    PreparedClip out{input, d.input.effectiveColorSpace(), d.source.fps.value_or(info.fps), 1, false};
    if (d.source.fullyExposed) return out;
    if (std::string w = fullExposureWarning(d.source); !w.empty() && !quiet)
        std::cerr << "timelight: warning: " << quoted(doc.path) << ": " << w << "\n";
    const int k = inBetweenFrames(d.source);
    out.factor = k + 1;
    out.fps = out.fps * (k + 1);
    if (k == 0) return out;

    CacheKey key;
    key.add("shutter-full-exposure/1").addMedia(input).add(static_cast<std::int64_t>(k));
    key.add(colorSpaceName(out.colorSpace)).addJson(writeFields(d.source.interpolate));
    const fs::path cacheFolder = documentCacheFolder(doc);
    const std::string pattern = "frame.%06d.exr";
    if (auto entry = findCacheEntry(cacheFolder, "shutter-full-exposure", key)) {
        out.path = (*entry / pattern).string();
        out.colorSpace = ColorSpace::linear();
        out.cached = true;
        return out;
    }
    if (noPrepare)
        return Error::badInput(quoted(doc.path) + ": the full-exposure frames of " + quoted(d.input.path) +
                               " are not prepared (render without --no-prepare to make them).");
    auto writer = CacheEntryWriter::begin(cacheFolder, "shutter-full-exposure", key);
    if (!writer) return writer.error();
    const int n = info.frameCount;
    const int total = (n - 1) * (k + 1) + 1;
    int written = 0;
    auto write = [&](ConstImageView linear) -> Status {
        char name[64];
        std::snprintf(name, sizeof name, "frame.%06d.exr", written);
        if (Status s = writeImage((writer->dir() / name).string(), convert(linear, PixelType::Half)); !s) return s;
        ++written;
        if (!progress.step("full exposure", written, total)) return Error::cancelled();
        return {};
    };
    auto first = (*src)->read(0);
    if (!first) return first.error();
    Image prev = toLinearFloat(first->view(), out.colorSpace);
    SilentProgress quietSteps;
    for (int i = 0; i + 1 < n; ++i) {
        if (Status s = write(prev.view()); !s) return s.error();
        auto raw = (*src)->read(i + 1);
        if (!raw) return raw.error();
        Image next = toLinearFloat(raw->view(), out.colorSpace);
        auto flow = vision::computeFlowPair(prev.view(), next.view(), {}, quietSteps);
        if (!flow) return flow.error();
        auto mids = vision::interpolateFrames(prev.view(), next.view(), *flow, k, d.source.interpolate, quietSteps);
        if (!mids) return mids.error();
        for (const auto& m : *mids)
            if (Status s = write(m.view()); !s) return s.error();
        prev = std::move(next);
    }
    if (Status s = write(prev.view()); !s) return s.error();
    auto dir = writer->commit({{"source", d.input.path}, {"in_between", k}, {"frames", total}});
    if (!dir) return dir.error();
    out.path = (*dir / pattern).string();
    out.colorSpace = ColorSpace::linear();
    return out;
}

}  // namespace tl::shutter
