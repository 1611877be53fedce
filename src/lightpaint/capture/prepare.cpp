#include "lightpaint/capture/prepare.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

#include "core/cache/disk_cache.h"
#include "core/io/atomic_file.h"
#include "core/io/frame_source.h"
#include "core/io/image_io.h"
#include "core/parallel.h"

namespace tl::lightpaint {

namespace fs = std::filesystem;

std::string prepareKeyText(const std::vector<std::string>& videos, const PrepareParams& params) {
    CacheKey k;
    // "+problems": bundles from before the preparation's problems were recorded are made again.
    k.add(std::string_view("lightpaint-capture-v")).add(static_cast<std::int64_t>(kBundleVersion)).add(std::string_view("+problems"));
    for (const std::string& v : videos) {
        // The file itself, however the project names it: the same video reached through a
        // symbolic link or "..", from a project anywhere, is the same preparation.
        std::error_code ec;
        const fs::path real = fs::weakly_canonical(fs::absolute(v, ec), ec);
        k.addMedia(ec || real.empty() ? v : real.string());
    }
    k.addJson(writeFields(params));
    return k.hex();
}

int detectAmbientFrames(int firstSeen, const std::vector<double>& b) {
    int rise = static_cast<int>(b.size());
    if (!b.empty()) {
        double mean = b[0];
        for (std::size_t f = 1; f < b.size(); ++f) {
            if (b[f] > mean * 1.02 + 0.002) { rise = static_cast<int>(f); break; }
            mean = (mean * f + b[f]) / (f + 1);
        }
    }
    int first = firstSeen < 0 ? rise : std::min(firstSeen, rise);
    return std::max(0, first - 1);
}

std::vector<int> assignPasses(const std::vector<TrackSample>& t) {
    const int n = static_cast<int>(t.size());
    std::vector<int> pass(n, -1);
    int turn = -1, first = n, last = -1;
    for (int i = 0; i < n; ++i)
        if (t[i].state != TrackState::None) { first = std::min(first, i); last = i; }
    float best = -1e30f;
    for (int i = 0; i < n; ++i) {
        if (t[i].state == TrackState::None) continue;
        double s = 0;
        int c = 0;
        // One window size for every frame, whole windows only: the ends are not biased.
        const int half = std::min(15, (last - first) / 4);
        if (i - half < first || i + half > last) continue;
        for (int k = i - half; k <= i + half; ++k)
            if (t[k].state != TrackState::None) { s += t[k].position.x; ++c; }
        const float x = static_cast<float>(s / c);
        if (x > best) { best = x; turn = i; }
    }
    for (int i = 0; i < n; ++i)
        if (t[i].state != TrackState::None) pass[i] = i <= turn ? 0 : 1;
    return pass;
}

Side personSide(ConstImageView f, ConstImageView t, float lightX, int pass, bool* guessed) {
    const int w = f.width(), h = f.height();
    const int lx = std::clamp(static_cast<int>(lightX), 0, w);
    std::vector<double> col(w, 0.0);
    parallelFor(w, [&](int x0, int x1) {
        for (int x = x0; x < x1; ++x) {
            double s = 0;
            for (int y = 0; y < h; ++y) {
                const float* a = f.row<float>(y) + 3 * x;
                const float* b = t.row<float>(y) + 3 * x;
                s += std::max(0.0f, (b[0] + b[1] + b[2] - a[0] - a[1] - a[2]) / 3.0f);
            }
            col[x] = s / h;
        }
    });
    double left = 0, right = 0;
    for (int x = 0; x < lx; ++x) left += col[x];
    for (int x = lx; x < w; ++x) right += col[x];
    left /= std::max(1, lx);
    right /= std::max(1, w - lx);
    const double m = std::max(left, right);
    const bool alike = m < 1e-4 || std::abs(left - right) < 0.1 * m;
    if (guessed) *guessed = alike;
    if (alike) return pass == 0 ? Side::Left : Side::Right;
    return left > right ? Side::Left : Side::Right;
}

namespace {

Image toU8(ConstImageView rgb) {
    Image out(rgb.width(), rgb.height(), 3, PixelType::U8);
    for (int y = 0; y < rgb.height(); ++y) {
        const float* s = rgb.row<float>(y);
        std::uint8_t* d = out.row<std::uint8_t>(y);
        for (int x = 0; x < rgb.width() * 3; ++x)
            d[x] = static_cast<std::uint8_t>(std::lround(std::clamp(s[x], 0.0f, 1.0f) * 255.0f));
    }
    return out;
}

void subtractInPlace(ImageView a, ConstImageView b) {
    parallelFor(a.height(), [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y) {
            float* d = a.row<float>(y);
            const float* s = b.row<float>(y);
            for (int x = 0; x < a.width() * 3; ++x) d[x] -= s[x];
        }
    });
}

struct LayerResult {
    CaptureLayer layer;
    std::vector<CapturedLight> lights;
    std::vector<PreparationProblem> problems;
};

/// The problem of `kind` for these frames of `layer` (none when there are no frames).
void noteProblem(std::vector<PreparationProblem>& out, const char* kind, int layer, std::vector<int> frames,
                 const std::string& what) {
    if (frames.empty()) return;
    const std::string n = std::to_string(frames.size()) + (frames.size() == 1 ? " frame" : " frames");
    out.push_back({kind, what.substr(0, what.find("{n}")) + n + what.substr(what.find("{n}") + 3), layer, std::move(frames)});
}

/// Merges consecutive near-duplicate lighting images: an accumulator of the pending one.
struct Pending {
    bool active = false;
    Image sum;
    CapturedLight light;
    glm::vec2 posSum{0.0f};
    float sizeSum = 0.0f;
};

Status flush(Pending& p, const fs::path& folder, LightStorage storage, std::vector<CapturedLight>& out, int& fileIndex) {
    if (!p.active) return {};
    const float n = static_cast<float>(p.light.frameCount);
    if (p.light.frameCount > 1)
        for (int y = 0; y < p.sum.height(); ++y)
            for (int x = 0; x < p.sum.width() * 3; ++x) p.sum.row<float>(y)[x] /= n;
    p.light.position = p.posSum / n;
    p.light.size = p.sizeSum / n;
    p.light.file = lightFileName(fileIndex++, storage);
    if (Status s = writeLightFile(folder / p.light.file, p.sum.view(), storage); !s) return s;
    out.push_back(p.light);
    p.active = false;
    return {};
}

Expected<LayerResult> prepareLayer(const std::string& video, int layerIndex, const PrepareParams& P,
                                   const fs::path& folder, LightStorage storage, int& fileIndex, int expectW, int expectH,
                                   Linearization& lin, Progress& progress) {
    auto opened = openFrameSource(video);
    if (!opened) return opened.error();
    FrameSource& src = **opened;
    const SourceInfo info = src.info();
    const int n = info.frameCount, w = info.width, h = info.height;
    if (expectW > 0 && (w != expectW || h != expectH))
        return Error::badInput(quoted(video) + " is " + std::to_string(w) + "x" + std::to_string(h) +
                               "; the first capture video is " + std::to_string(expectW) + "x" + std::to_string(expectH) + ".");
    if (n < 2 + P.minLightFrames)
        return Error::badInput(quoted(video) + " has " + std::to_string(n) + " frames; a light-painting capture needs at least " +
                               std::to_string(2 + P.minLightFrames) + " (ambient frames, then the moving light).");
    const ColorSpace cs = P.colorSpace.value_or(isMoviePath(video) ? ColorSpace::rec709() : defaultColorSpaceForPath(video));
    lin = fitLinearization(cs);

    // ---- pass 1: detection, tracking, brightness, guide frames ----
    const int k = std::min(P.fill.guideFrames, n);
    std::vector<int> guideIndex(k);
    for (int i = 0; i < k; ++i) guideIndex[i] = static_cast<int>((static_cast<long long>(i) * n) / k);
    std::vector<Image> guide;
    std::vector<TrackSample> track(n);
    std::vector<double> brightness(n);
    LightTracker tracker(P.track);
    int firstSeen = -1, gi = 0;
    for (int f = 0; f < n; ++f) {
        auto raw = src.read(f);
        if (!raw) return raw.error();
        Image rgb = encodedRgb(raw->view());
        Detection det = detectLights(rgb.view(), P.detect);
        track[f] = tracker.feed(rgb.view(), det);
        if (firstSeen < 0 && track[f].state == TrackState::Seen) firstSeen = f;
        double s = 0;
        for (int y = 0; y < h; y += 2) {
            const float* r = rgb.row<float>(y);
            for (int x = 0; x < w * 3; x += 3) s += r[x] + r[x + 1] + r[x + 2];
        }
        brightness[f] = s / (3.0 * ((h + 1) / 2) * w);
        if (gi < k && guideIndex[gi] == f) { guide.push_back(toU8(rgb.view())); ++gi; }
        if (!progress.step("prepare: tracking the light", f + 1, n)) return Error::cancelled();
    }
    if (firstSeen < 0)
        return Error::badInput(quoted(video) + ": no light found (no region saturated on all channels); is this a light-painting capture?");
    int ambient = P.ambientFrames ? *P.ambientFrames : detectAmbientFrames(firstSeen, brightness);
    if (ambient < 1)
        return Error::badInput(quoted(video) + ": the light is there from the first frame, so the ambient light cannot be measured; "
                               "start the capture before the light enters, or give --ambient-frames N.");
    if (ambient >= n - P.minLightFrames)
        return Error::badInput(quoted(video) + ": " + std::to_string(ambient) + " ambient frames leave fewer than " +
                               std::to_string(P.minLightFrames) + " frames with the light.");
    for (int f = 0; f < ambient; ++f) track[f] = {};
    fillOcclusions(track);
    std::vector<int> passes = assignPasses(track);
    int tracked = 0;
    for (const TrackSample& t : track) tracked += t.state != TrackState::None;
    if (tracked < P.minLightFrames)
        return Error::badInput(quoted(video) + ": the light was tracked in " + std::to_string(tracked) +
                               " frames; a capture needs at least " + std::to_string(P.minLightFrames) + ".");

    LayerResult out;
    {
        // What the artist should know: where the light went missing between its first and last
        // sighting (those frames are left out), where it was hidden (interpolated).
        int firstTracked = -1, lastTracked = -1;
        for (int f = 0; f < n; ++f)
            if (track[f].state != TrackState::None) lastTracked = f, firstTracked = firstTracked < 0 ? f : firstTracked;
        std::vector<int> lost, hidden;
        for (int f = std::max(ambient, firstTracked); f <= lastTracked; ++f) {
            if (track[f].state == TrackState::None) lost.push_back(f);
            if (track[f].state == TrackState::Occluded) hidden.push_back(f);
        }
        noteProblem(out.problems, "light-lost", layerIndex, std::move(lost),
                    "The light was not found in {n} between its first and last sighting; they are left out of the lighting.");
        noteProblem(out.problems, "light-hidden", layerIndex, std::move(hidden),
                    "The light was hidden in {n} (behind the person or a prop); its position there is interpolated.");
    }

    // ---- pass 2: ambient, guide, lighting images ----
    Image A(w, h, 3, PixelType::Float);
    for (int f = 0; f < ambient; ++f) {
        auto raw = src.read(f);
        if (!raw) return raw.error();
        Image l = linearizeFrame(raw->view(), lin);
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w * 3; ++x) A.row<float>(y)[x] += l.row<float>(y)[x] / ambient;
        if (!progress.step("prepare: ambient light", f + 1, ambient)) return Error::cancelled();
    }
    // The guide frames stay 8-bit (memory: 6 MB each at 1080p); T linearizes them through a table.
    std::vector<float> lut(256);
    for (int i = 0; i < 256; ++i) lut[i] = lin.apply(i / 255.0f);
    std::vector<ConstImageView> guideViews;
    for (const Image& g : guide) guideViews.push_back(g.view());
    Image T = trimmedMean(guideViews, P.fill.trim, lut);
    Image G = T.clone();
    subtractInPlace(G.view(), A.view());
    // A guide frame's lighting image (linear − A) over a box, for the gradient statistic.
    auto lightingCrop = [&](int i, const PixelRect& b) {
        Image c(b.width(), b.height(), 3, PixelType::Float);
        for (int y = 0; y < b.height(); ++y) {
            const std::uint8_t* s8 = guide[i].row<std::uint8_t>(b.y0 + y) + 3 * b.x0;
            const float* a = A.row<float>(b.y0 + y) + 3 * b.x0;
            float* d = c.row<float>(y);
            for (int x = 0; x < 3 * b.width(); ++x) d[x] = lut[s8[x]] - a[x];
        }
        return c;
    };

    const std::string ambientName = "ambient_" + std::to_string(layerIndex) + ".exr";
    if (Status s = writeImage((folder / ambientName).string(), A.view()); !s) return s.error();
    if (Status s = writeImage((folder / ("guide_" + std::to_string(layerIndex) + ".exr")).string(),
                              convert(T.view(), PixelType::Half));
        !s)
        return s.error();

    out.layer = {video, n, info.fps, ambient, ambientName};
    std::vector<int> sideGuessed;
    Pending pending;
    SilentProgress quiet;
    for (int f = ambient; f < n; ++f) {
        if (!progress.step("prepare: lighting images", f - ambient + 1, n - ambient)) return Error::cancelled();
        const TrackSample& t = track[f];
        if (t.state == TrackState::None) continue;
        auto raw = src.read(f);
        if (!raw) return raw.error();
        Image L = linearizeFrame(raw->view(), lin);
        bool guessed = false;
        const Side side = personSide(L.view(), A.view(), t.position.x, passes[f], &guessed);
        if (guessed) sideGuessed.push_back(f);
        subtractInPlace(L.view(), A.view());
        if (t.state == TrackState::Seen) {
            Image rgb = encodedRgb(raw->view());
            Detection det = detectLights(rgb.view(), P.detect);
            Image mask(w, h, 1, PixelType::Float);
            for (int y = 0; y < h; ++y) {
                const float* l = det.labels.row<float>(y);
                float* m = mask.row<float>(y);
                for (int x = 0; x < w; ++x) m[x] = l[x] == static_cast<float>(t.regionLabel) ? 1.0f : 0.0f;
            }
            mask = growMask(mask.view(), P.fill.growPx);
            // k: the top-1 % gradient rule over the guide frames whose light is away from the region.
            PixelRect box = maskBounds(mask.view(), 2);
            std::vector<Image> crops;
            for (int i = 0; i < k; ++i) {
                const TrackSample& gt = track[guideIndex[i]];
                if (gt.state == TrackState::Seen &&
                    glm::length(gt.position - t.position) < 0.5f * (gt.size + t.size) + 2.0f * P.fill.growPx +
                                                                 0.5f * std::max(box.width(), box.height()))
                    continue;
                crops.push_back(lightingCrop(i, box));
            }
            std::vector<ConstImageView> uncovered;
            for (const Image& c : crops) uncovered.push_back(c.view());
            float scale = 1.0f;
            const float gGuide = topGradientMean(G.view(), box, P.fill.topFraction);
            const float gFrames = topGradientMeanPooled(uncovered, {0, 0, box.width(), box.height()}, P.fill.topFraction);
            if (gGuide > 1e-6f && gFrames > 0.0f) scale = std::clamp(gFrames / gGuide, 0.125f, 8.0f);
            if (Status s = fillRegion(L.view(), mask.view(), G.view(), scale, P.fill.poisson, quiet); !s) return s.error();
            if (P.fill.removeSpecular) {
                Image spec = saturatedMask(rgb.view(), P.fill.specularThreshold, mask.view());
                spec = growMask(spec.view(), P.fill.growPx);
                for (int y = 0; y < h; ++y)
                    for (int x = 0; x < w; ++x)
                        if (mask.row<float>(y)[x] > 0.5f) spec.row<float>(y)[x] = 0.0f;
                if (Status s = fillRegion(L.view(), spec.view(), G.view(), 1.0f, P.fill.poisson, quiet); !s) return s.error();
            }
        }
        const bool merge = pending.active && pending.light.pass == passes[f] &&
                           glm::length(pending.posSum / static_cast<float>(pending.light.frameCount) - t.position) < P.mergePx;
        if (merge) {
            for (int y = 0; y < h; ++y)
                for (int x = 0; x < w * 3; ++x) pending.sum.row<float>(y)[x] += L.row<float>(y)[x];
            pending.posSum += t.position;
            pending.sizeSum += t.size;
            pending.light.frameCount++;
            pending.light.occluded = pending.light.occluded && t.state == TrackState::Occluded;
            continue;
        }
        if (Status s = flush(pending, folder, storage, out.lights, fileIndex); !s) return s.error();
        pending.active = true;
        pending.sum = std::move(L);
        pending.posSum = t.position;
        pending.sizeSum = t.size;
        pending.light = {};
        pending.light.pass = passes[f];
        pending.light.person = side;
        pending.light.layer = layerIndex;
        pending.light.firstFrame = f;
        pending.light.frameCount = 1;
        pending.light.occluded = t.state == TrackState::Occluded;
    }
    if (Status s = flush(pending, folder, storage, out.lights, fileIndex); !s) return s.error();
    noteProblem(out.problems, "person-side-guessed", layerIndex, std::move(sideGuessed),
                "The person's side of the light could not be told in {n}; it was taken from the direction of the pass.");
    return out;
}

}  // namespace

Status prepareCapture(const std::vector<std::string>& videos, const PrepareParams& params, const fs::path& folder,
                      Progress& progress, LightStorage storage) {
    if (videos.empty()) return Error::usage("lightpaint prepare needs at least one capture video.");
    std::error_code ec;
    fs::create_directories(folder / "L", ec);
    if (ec) return Error::badInput(quoted(folder.string()) + ": could not create the folder (" + ec.message() + ").");
    std::vector<CaptureLayer> layers;
    std::vector<CapturedLight> lights;
    std::vector<PreparationProblem> problems;
    Linearization lin;
    int fileIndex = 0, w = 0, h = 0;
    for (std::size_t i = 0; i < videos.size(); ++i) {
        Linearization l;
        auto r = prepareLayer(videos[i], static_cast<int>(i), params, folder, storage, fileIndex, w, h, l, progress);
        if (!r) return r.error();
        if (i == 0) {
            lin = l;
            auto info = openFrameSource(videos[0]);
            if (!info) return info.error();
            w = (*info)->info().width;
            h = (*info)->info().height;
        }
        layers.push_back(r->layer);
        lights.insert(lights.end(), r->lights.begin(), r->lights.end());
        problems.insert(problems.end(), r->problems.begin(), r->problems.end());
    }
    nlohmann::json j = bundleManifest(storage, w, h, lin, layers, lights, writeFields(params), problems);
    std::FILE* f = std::fopen((folder / "bundle.json").c_str(), "wb");
    if (!f) return Error::badInput(quoted((folder / "bundle.json").string()) + ": cannot write.");
    const std::string text = j.dump(1);
    const bool ok = std::fwrite(text.data(), 1, text.size(), f) == text.size();
    if (!closeSynced(f) || !ok) return Error::badInput(quoted((folder / "bundle.json").string()) + ": cannot write.");
    return {};
}

Status exportCapture(const std::vector<std::string>& videos, const PrepareParams& params, const fs::path& target,
                     Progress& progress, LightStorage storage) {
    const fs::path abs = fs::absolute(target);
    const fs::path tmp = abs.parent_path() / ("." + abs.filename().string() + ".tmp-" + std::to_string(::getpid()));
    std::error_code ec;
    fs::remove_all(tmp, ec);
    struct Cleanup {
        fs::path p;
        ~Cleanup() {
            std::error_code e;
            if (!p.empty()) fs::remove_all(p, e);
        }
    } cleanup{tmp};
    if (Status s = prepareCapture(videos, params, tmp, progress, storage); !s) return s;
    if (fs::exists(abs)) {
        if (!fs::exists(abs / "bundle.json") && !fs::is_empty(abs, ec))
            return Error::badInput(quoted(target.string()) + " exists and is not a capture bundle; choose another folder.");
        const fs::path old = abs.parent_path() / ("." + abs.filename().string() + ".old-" + std::to_string(::getpid()));
        fs::rename(abs, old, ec);
        if (ec) return Error::badInput(quoted(target.string()) + ": could not replace it (" + ec.message() + ").");
        fs::rename(tmp, abs, ec);
        if (ec) {
            fs::rename(old, abs, ec);
            return Error::badInput(quoted(target.string()) + ": could not write it.");
        }
        fs::remove_all(old, ec);
    } else {
        fs::rename(tmp, abs, ec);
        if (ec) return Error::badInput(quoted(target.string()) + ": could not create it (" + ec.message() + ").");
    }
    cleanup.p.clear();
    return {};
}

}  // namespace tl::lightpaint
