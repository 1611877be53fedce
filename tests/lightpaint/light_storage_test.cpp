// The capture bundle's lighting images on disk (capture/light_codec.h, bundle version 2): the
// quantization's error bound, the decoder giving back exactly what was quantized, the sizes and
// the relit strokes' error against the raw halves of version 1 on small synthetic captures, old
// bundles still read, and damaged files reported by name.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>

#include "core/cache/disk_cache.h"
#include "core/document/document.h"
#include "lightpaint/capture/light_codec.h"
#include "lightpaint/capture/prepare.h"
#include "lightpaint/render.h"
#include "lightpaint/sample_capture.h"
#include "lightpaint/strokes.h"
#include "support/test_support.h"

namespace tl::lightpaint {

namespace fs = std::filesystem;

namespace {

/// A smooth light (a falloff like the sample capture's) plus Gaussian noise of σ `noise`, some
/// negative values (a shadow), Float RGB.
Image syntheticLighting(int w, int h, float noise, unsigned seed = 7) {
    Image img(w, h, 3, PixelType::Float);
    std::mt19937 rng(seed);
    std::normal_distribution<float> n(0.0f, 1.0f);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const float dx = x - 0.3f * w, dy = y - 0.5f * h, d2 = (dx * dx + dy * dy) / (0.05f * w * w);
            const float shadow = (x > 0.7f * w && y < 0.3f * h) ? -0.02f : 0.0f;
            for (int c = 0; c < 3; ++c)
                img.row<float>(y)[3 * x + c] = 0.4f * (1.0f + 0.2f * c) / std::pow(1.0f + d2, 1.5f) + shadow + noise * n(rng);
        }
    return img;
}

std::vector<std::uint8_t> fileBytes(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void writeBytes(const fs::path& p, const std::vector<std::uint8_t>& b) {
    std::ofstream(p, std::ios::binary | std::ios::trunc).write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}

std::uintmax_t lightingBytes(const fs::path& bundle) {
    std::uintmax_t n = 0;
    for (const auto& e : fs::directory_iterator(bundle / "L")) n += e.file_size();
    return n;
}

/// Two bundles of one capture: raw halves (version 1) and compressed (version 2).
struct Pair {
    tl::test::ScratchDir dir;
    SampleCaptureParams params;
    std::shared_ptr<CaptureBundle> raw, compressed;
};

std::unique_ptr<Pair> preparePair(float noise) {
    auto p = std::make_unique<Pair>();
    p->params.width = 240;
    p->params.height = 135;
    p->params.passFrames = 24;
    p->params.heightPx = 80.0f;
    p->params.noise = noise;
    const std::string video = p->dir.file("capture.mkv");
    EXPECT_TRUE(writeSampleCapture(p->params, video).ok());
    PrepareParams pp;
    pp.colorSpace = ColorSpace::power(2.2f);
    SilentProgress progress;
    EXPECT_TRUE(exportCapture({video}, pp, p->dir.file("raw"), progress, LightStorage::Raw).ok());
    EXPECT_TRUE(exportCapture({video}, pp, p->dir.file("compressed"), progress).ok());
    auto r = CaptureBundle::open(p->dir.file("raw"));
    auto c = CaptureBundle::open(p->dir.file("compressed"));
    EXPECT_TRUE(r.ok() && c.ok());
    if (r) p->raw = *r;
    if (c) p->compressed = *c;
    return p;
}

/// Three wavy strokes across the frame, as sampled light (no trail).
std::vector<LightSample> paintedStrokes(int w, int h) {
    std::vector<LightSample> all;
    for (int k = 0; k < 3; ++k) {
        Stroke s;
        s.kind = StrokeKind::Spline;
        for (int i = 0; i <= 4; ++i) {
            ControlPoint c;
            c.x = 0.1f * w + 0.2f * w * i;
            c.y = (0.3f + 0.2f * k) * h + 0.08f * h * std::sin(float(i + k));
            c.intensity = 0.05f;
            s.points.push_back(c);
        }
        auto v = sampleStroke(s);
        all.insert(all.end(), v.begin(), v.end());
    }
    return all;
}

Image lightingWith(const std::shared_ptr<CaptureBundle>& b, std::span<const LightSample> samples) {
    auto r = Relighter::create(b, RelightParams{});
    EXPECT_TRUE(r.ok());
    Painting p(*r);
    Status s = p.add(samples, false);
    EXPECT_TRUE(s.ok()) << (s ? "" : s.error().message);
    return p.lighting().clone();
}

/// PSNR (dB) of `test` against `ref` over the pixels where the light reaches: the reference's
/// lighting (mean of the channels) above 1 % of its maximum; the peak is that maximum.
double psnrWhereLit(const Image& ref, const Image& test, double* litFraction = nullptr) {
    double peak = 0;
    for (int y = 0; y < ref.height(); ++y)
        for (int x = 0; x < ref.width(); ++x) {
            const float* r = ref.row<float>(y) + 3 * x;
            peak = std::max(peak, (r[0] + r[1] + r[2]) / 3.0);
        }
    double se = 0;
    std::size_t n = 0, pixels = 0;
    for (int y = 0; y < ref.height(); ++y)
        for (int x = 0; x < ref.width(); ++x, ++pixels) {
            const float* r = ref.row<float>(y) + 3 * x;
            const float* t = test.row<float>(y) + 3 * x;
            if ((r[0] + r[1] + r[2]) / 3.0 < 0.01 * peak) continue;
            for (int c = 0; c < 3; ++c) se += (double(r[c]) - t[c]) * (double(r[c]) - t[c]);
            n += 3;
        }
    if (litFraction) *litFraction = static_cast<double>(n / 3) / static_cast<double>(pixels);
    return 10.0 * std::log10(peak * peak / (se / static_cast<double>(n)));
}

}  // namespace

TEST(LightCodec, QuantizationErrorIsTheFloorStepOrTheMantissasHalfUlp) {
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> e(-22.0f, 6.0f);
    for (int m : {4, 6, 8})
        for (int s : {-16, -12, -8}) {
            for (int i = 0; i < 20000; ++i) {
                const float v = (i % 2 ? -1.0f : 1.0f) * std::exp2(e(rng));
                const float q = quantizeLightValue(v, m, s);
                const float bound = std::max(std::ldexp(1.0f, s - 1), std::fabs(v) * std::ldexp(1.0f, -(m + 1)));
                ASSERT_LE(std::fabs(q - v), bound * 1.0001f) << "v " << v << " m " << m << " s " << s;
                ASSERT_EQ(quantizeLightValue(q, m, s), q);           // idempotent
                ASSERT_EQ(static_cast<float>(half(q)), q);           // exactly a half
                ASSERT_TRUE(q == 0.0f || std::signbit(q) == std::signbit(v));
            }
        }
}

TEST(LightCodec, NonFiniteAndHugeValuesAreClampedToTheHalfRange) {
    EXPECT_EQ(quantizeLightValue(std::nanf(""), 6, -12), 0.0f);
    // The largest 6-bit-mantissa value ≤ 65504 (the largest half): 2^15 · (1 + 63/64).
    EXPECT_EQ(quantizeLightValue(INFINITY, 6, -12), 65024.0f);
    EXPECT_EQ(quantizeLightValue(-1e9f, 6, -12), -65024.0f);
    Image img(8, 2, 3, PixelType::Float);
    img.row<float>(0)[0] = std::nanf("");
    img.row<float>(0)[1] = INFINITY;
    img.row<float>(1)[5] = -1e9f;
    const auto bytes = encodeLightImage(img.view());
    auto layout = readLightLayout(bytes, 8, 2, "x.tll");
    ASSERT_TRUE(layout.ok()) << layout.error().message;
    Image out(8, 2, 3, PixelType::Half);
    ASSERT_TRUE(decodeLightImage(bytes, *layout, out.view(), "x.tll").ok());
    EXPECT_EQ(static_cast<float>(out.row<half>(0)[0]), 0.0f);
    EXPECT_EQ(static_cast<float>(out.row<half>(0)[1]), 65024.0f);
    EXPECT_EQ(static_cast<float>(out.row<half>(1)[5]), -65024.0f);
}

TEST(LightCodec, TheNoiseEstimateFindsTheSigmaUnderASmoothLight) {
    for (float sigma : {0.0005f, 0.002f, 0.008f}) {
        const float est = estimateLightNoise(syntheticLighting(320, 180, sigma).view());
        EXPECT_NEAR(est, sigma, 0.1f * sigma) << sigma;
    }
    EXPECT_EQ(estimateLightNoise(Image(64, 32, 3, PixelType::Float).view()), 0.0f);
    // The floor step: the largest power of two ≤ σ, within [2^-16, 2^-8].
    EXPECT_EQ(floorStepLog2(0.002f), -9);  // 2^-9 = 0.00195
    EXPECT_EQ(floorStepLog2(0.0f), -16);
    EXPECT_EQ(floorStepLog2(1.0f), -8);
}

TEST(LightCodec, DecodingGivesExactlyTheQuantizedValuesInAQuarterOfTheBytes) {
    for (float sigma : {0.0f, 0.002f}) {
        const int w = 320, h = 180;
        Image img = syntheticLighting(w, h, sigma);
        const auto bytes = encodeLightImage(img.view());
        auto layout = readLightLayout(bytes, w, h, "L/000000.tll");
        ASSERT_TRUE(layout.ok()) << layout.error().message;
        EXPECT_EQ(layout->mantissaBits, 6);
        EXPECT_EQ(layout->stepLog2, floorStepLog2(estimateLightNoise(img.view())));
        Image out(w, h, 3, PixelType::Half);
        ASSERT_TRUE(decodeLightImage(bytes, *layout, out.view(), "L/000000.tll").ok());
        std::size_t differ = 0;
        for (int y = 0; y < h; ++y)
            for (int i = 0; i < 3 * w; ++i)
                differ += static_cast<float>(out.row<half>(y)[i]) !=
                          quantizeLightValue(img.row<float>(y)[i], layout->mantissaBits, layout->stepLog2);
        EXPECT_EQ(differ, 0u);
        // Raw halves take 6 bytes a pixel. Measured: 0.63 (no noise) and 1.22 bytes a pixel (σ = 0.002).
        const double perPixel = static_cast<double>(bytes.size()) / (w * h);
        EXPECT_LT(perPixel, sigma == 0.0f ? 0.75 : 1.4) << sigma;
    }
}

TEST(LightCodec, DamagedFilesAreErrorsNamingThemNeverOtherPixels) {
    const int w = 160, h = 90;
    Image img = syntheticLighting(w, h, 0.002f);
    const auto good = encodeLightImage(img.view());
    auto layout = readLightLayout(good, w, h, "L/000007.tll");
    ASSERT_TRUE(layout.ok());
    Image out(w, h, 3, PixelType::Half);
    auto expectError = [&](const std::string& message, const std::string& what) {
        EXPECT_NE(message.find("L/000007.tll"), std::string::npos) << message;
        EXPECT_NE(message.find(what), std::string::npos) << message;
        EXPECT_NE(message.find("prepare"), std::string::npos) << message;
    };
    // A byte of a band's data flipped: found by the band's checksum when decoded.
    for (std::size_t band : {std::size_t{0}, layout->bandBytes.size() - 1}) {
        auto bad = good;
        bad[layout->bandOffset[band] + layout->bandBytes[band] / 2] ^= 0x10;
        auto l = readLightLayout(bad, w, h, "L/000007.tll");
        ASSERT_TRUE(l.ok());
        Status s = decodeLightImage(bad, *l, out.view(), "L/000007.tll");
        ASSERT_FALSE(s.ok());
        expectError(s.error().message, "damaged");
    }
    // Truncated, a header byte changed, the band table changed: found on open.
    auto cut = good;
    cut.resize(cut.size() - 10);
    auto l = readLightLayout(cut, w, h, "L/000007.tll");
    ASSERT_FALSE(l.ok());
    expectError(l.error().message, "bytes");
    for (std::size_t at : {std::size_t{17}, std::size_t{34}}) {
        auto bad = good;
        bad[at] ^= 0x01;
        l = readLightLayout(bad, w, h, "L/000007.tll");
        ASSERT_FALSE(l.ok()) << at;
        expectError(l.error().message, "checksum");
    }
    // Another size than the bundle's.
    l = readLightLayout(good, w + 1, h, "L/000007.tll");
    ASSERT_FALSE(l.ok());
    EXPECT_NE(l.error().message.find("160x90"), std::string::npos) << l.error().message;
}

TEST(LightStorage, CompressedBundlesAreSmallAndPaintWithin48dBOfRawHalves) {
    // Noise-free and with sensor noise of 1.5 code values (8-bit): the sizes and the relit
    // strokes' error where the light reaches, against the same capture prepared raw.
    for (float noise : {0.0f, 1.5f}) {
        auto p = preparePair(noise);
        ASSERT_TRUE(p->raw && p->compressed);
        EXPECT_EQ(p->raw->version(), 1);
        EXPECT_EQ(p->compressed->version(), 2);
        ASSERT_EQ(p->raw->lights().size(), p->compressed->lights().size());
        const double raw = static_cast<double>(lightingBytes(p->dir.file("raw")));
        const double packed = static_cast<double>(lightingBytes(p->dir.file("compressed")));
        const double perPixel = packed / (static_cast<double>(p->params.width) * p->params.height * p->raw->lights().size());
        EXPECT_DOUBLE_EQ(raw, 6.0 * p->params.width * p->params.height * p->raw->lights().size());
        // Measured: 0.55 bytes a pixel without noise, 1.34 with it (raw: 6; the 6 GB per
        // minute of 1080p at 30 fps is 1.6).
        EXPECT_LT(perPixel, noise == 0.0f ? 0.65 : 1.5) << noise;
        const auto samples = paintedStrokes(p->params.width, p->params.height);
        const Image ref = lightingWith(p->raw, samples), got = lightingWith(p->compressed, samples);
        double lit = 0;
        const double db = psnrWhereLit(ref, got, &lit);
        EXPECT_GT(lit, 0.5);  // the measure covers most of the frame
        // Measured: 62.4 dB without noise, 52.0 dB with it.
        EXPECT_GT(db, 48.0) << noise;
    }
}

TEST(LightStorage, AVersion1BundleStillOpensAndPaintsExactlyItsHalves) {
    auto p = preparePair(0.0f);
    ASSERT_TRUE(p->raw);
    EXPECT_EQ(p->raw->lightsToHoldAtOnce(), INT_MAX);  // mapped, not cached
    LightSample s;
    s.position = p->raw->lights()[5].position;
    RelightParams plain;
    plain.personAware = false;
    auto r = Relighter::create(p->raw, plain);
    ASSERT_TRUE(r.ok());
    Painting painting(*r);
    ASSERT_TRUE(painting.add(std::span<const LightSample>(&s, 1), false).ok());
    auto held = p->raw->light(5);
    ASSERT_TRUE(held.ok());
    EXPECT_EQ(held->hold, nullptr);
    EXPECT_IMAGES_NEAR(painting.lighting().view(), convert(held->view, PixelType::Float).view(), 1e-6f);
}

TEST(LightStorage, ADamagedLightingImageIsReportedWhenPaintedWithAndAProjectsCacheEntryIsRebuilt) {
    auto p = preparePair(0.0f);
    ASSERT_TRUE(p->compressed);
    // A bundle folder: the open checks headers and sizes; a band's damage shows when it is
    // decoded, as an error naming the file, not as other light.
    fs::copy(p->dir.file("compressed"), p->dir.file("bad"), fs::copy_options::recursive);
    const std::string name = p->compressed->lights()[5].file;
    auto bytes = fileBytes(p->dir.file("bad/" + name));
    auto layout = readLightLayout(bytes, p->params.width, p->params.height, name);
    ASSERT_TRUE(layout.ok());
    bytes[layout->bandOffset[1] + 8] ^= 0x40;
    writeBytes(p->dir.file("bad/" + name), bytes);
    auto bad = CaptureBundle::open(p->dir.file("bad"));
    ASSERT_TRUE(bad.ok()) << bad.error().message;
    LightSample s;
    s.position = p->compressed->lights()[5].position;
    RelightParams plain;
    plain.personAware = false;
    auto r = Relighter::create(*bad, plain);
    ASSERT_TRUE(r.ok());
    Painting painting(*r);
    Status st = painting.add(std::span<const LightSample>(&s, 1), false);
    ASSERT_FALSE(st.ok());
    EXPECT_NE(st.error().message.find(name), std::string::npos) << st.error().message;
    EXPECT_NE(st.error().message.find("prepare"), std::string::npos) << st.error().message;

    // A project's cache entry with a truncated lighting image is prepared again.
    const std::string project = p->dir.file("p.json");
    nlohmann::json root = {{"capture", {{"videos", {{{"path", "capture.mkv"}, {"color_space", "gamma2.2"}}}}}},
                           {"strokes", nlohmann::json::array()}};
    ASSERT_TRUE(saveDocument(project, "lightpaint", root).ok());
    auto doc = loadDocument(project);
    ASSERT_TRUE(doc.ok()) << doc.error().message;
    auto d = readLightpaintDocument(*doc);
    ASSERT_TRUE(d.ok()) << d.error().message;
    SilentProgress progress;
    auto first = captureFor(*doc, *d, false, progress);
    ASSERT_TRUE(first.ok()) << first.error().message;
    EXPECT_EQ((*first)->version(), 2);
    const fs::path entry = (*first)->folder();
    fs::resize_file(entry / name, 100);
    auto again = captureFor(*doc, *d, true, progress);  // --no-prepare: the damage is seen, no guessing
    ASSERT_FALSE(again.ok());
    auto rebuilt = captureFor(*doc, *d, false, progress);
    ASSERT_TRUE(rebuilt.ok()) << rebuilt.error().message;
    EXPECT_GT(fs::file_size((*rebuilt)->folder() / name), 100u);
}

}  // namespace tl::lightpaint
