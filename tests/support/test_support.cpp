#include "support/test_support.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <sstream>

#include <unistd.h>

namespace tl::test {

ScratchDir::ScratchDir() {
    static std::atomic<int> counter{0};
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = info ? std::string(info->test_suite_name()) + "." + info->name() : "scratch";
    for (auto& c : name)
        if (!std::isalnum(static_cast<unsigned char>(c)) && c != '.') c = '_';
    m_path = fs::path(TL_BINARY_DIR) / "test-scratch" /
             (name + "-" + std::to_string(getpid()) + "-" + std::to_string(counter++));
    fs::remove_all(m_path);
    fs::create_directories(m_path);
}

ScratchDir::~ScratchDir() {
    std::error_code ec;
    fs::remove_all(m_path, ec);
}

fs::path sharedDataDir() {
    fs::path p(TL_SHARED_DATA_DIR);
    if (const char* env = std::getenv("TL_SHARED_DATA")) p = env;
    return fs::is_directory(p) ? fs::canonical(p) : fs::path();
}

::testing::AssertionResult imagesNear(ConstImageView a, ConstImageView b, float tol) {
    if (!(a.spec() == b.spec())) {
        return ::testing::AssertionFailure()
               << "specs differ: " << a.width() << "x" << a.height() << "x" << a.channels() << " "
               << pixelTypeName(a.type()) << " vs " << b.width() << "x" << b.height() << "x"
               << b.channels() << " " << pixelTypeName(b.type());
    }
    float worst = -1.f;
    int wx = 0, wy = 0, wc = 0;
    float va = 0, vb = 0;
    for (int y = 0; y < a.height(); ++y)
        for (int x = 0; x < a.width(); ++x)
            for (int c = 0; c < a.channels(); ++c) {
                float fa = sampleAsFloat(a, x, y, c), fb = sampleAsFloat(b, x, y, c);
                float d = std::fabs(fa - fb);
                if (std::isnan(fa) != std::isnan(fb)) d = INFINITY;
                if (d > worst) { worst = d; wx = x; wy = y; wc = c; va = fa; vb = fb; }
            }
    if (worst <= tol) return ::testing::AssertionSuccess();
    return ::testing::AssertionFailure() << "worst difference " << worst << " > " << tol << " at (" << wx
                                         << ", " << wy << ") channel " << wc << ": " << va << " vs " << vb;
}

double psnr(ConstImageView a, ConstImageView b, double peak) {
    double se = 0;
    std::size_t n = 0;
    for (int y = 0; y < a.height(); ++y)
        for (int x = 0; x < a.width(); ++x)
            for (int c = 0; c < a.channels(); ++c) {
                double d = sampleAsFloat(a, x, y, c) - sampleAsFloat(b, x, y, c);
                se += d * d;
                ++n;
            }
    double mse = se / std::max<std::size_t>(n, 1);
    return mse <= 0 ? 200.0 : 10.0 * std::log10(peak * peak / mse);
}

float noiseSample(int seed, int x, int y, int c, float lo, float hi) {
    std::uint32_t h = std::uint32_t(seed) * 73856093u ^ std::uint32_t(x) * 19349663u ^
                      std::uint32_t(y) * 83492791u ^ std::uint32_t(c) * 2654435761u;
    h ^= h >> 13;
    h *= 0x5bd1e995u;
    h ^= h >> 15;
    return lo + float(h & 0xffff) / 65536.0f * (hi - lo);
}

Image noiseImage(int seed, int w, int h, int channels, PixelType type, float lo, float hi) {
    Image f(w, h, channels, PixelType::Float);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < channels; ++c) f.at<float>(x, y, c) = noiseSample(seed, x, y, c, lo, hi);
    return type == PixelType::Float ? std::move(f) : convert(f.view(), type);
}

SelectionScores scoreSelection(ConstImageView sel, ConstImageView mask, ConstImageView core) {
    double s = 0, sm = 0, c = 0, sc = 0;
    for (int y = 0; y < sel.height(); ++y)
        for (int x = 0; x < sel.width(); ++x) {
            const bool a = sel.at<std::uint8_t>(x, y) >= 128;
            const bool m = mask.at<std::uint8_t>(x, y) >= 128;
            const bool k = core.at<std::uint8_t>(x, y) >= 128;
            s += a;
            sm += a && m;
            c += k;
            sc += a && k;
        }
    return {s > 0 ? sm / s : 0.0, c > 0 ? sc / c : 1.0};
}

std::vector<fs::path> listFiles(const fs::path& dir) {
    std::vector<fs::path> out;
    if (!fs::is_directory(dir)) return out;
    for (auto& e : fs::directory_iterator(dir))
        if (e.is_regular_file()) out.push_back(e.path());
    std::sort(out.begin(), out.end());
    return out;
}

}  // namespace tl::test
