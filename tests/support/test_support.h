#pragma once
// Shared helpers for timelight's tests: scratch folders, the shared real-footage data, and
// image comparisons that print the worst pixel.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "core/image/image.h"

namespace tl::test {

namespace fs = std::filesystem;

/// A fresh, empty folder under the build tree for one test; removed when the object dies.
class ScratchDir {
public:
    ScratchDir();
    ~ScratchDir();
    const fs::path& path() const { return m_path; }
    std::string file(const std::string& name) const { return (m_path / name).string(); }

private:
    fs::path m_path;
};

/// ../shared/data, or an empty path when it is absent (a user's clone).
fs::path sharedDataDir();

/// Every sample of a and b (same spec) within tol; on failure names the worst pixel and both values.
::testing::AssertionResult imagesNear(ConstImageView a, ConstImageView b, float tol);

/// PSNR in dB over all samples, values taken as float (integers normalized to 0…1).
double psnr(ConstImageView a, ConstImageView b, double peak = 1.0);

/// A deterministic pseudo-random image: sample (x, y, c) of `seed` is a hash mapped to [lo, hi),
/// made in float and converted to `type`.
float noiseSample(int seed, int x, int y, int c, float lo, float hi);
Image noiseImage(int seed, int w, int h, int channels, PixelType type, float lo, float hi);

/// A selection scored on the tennis clip (../shared/data/tennis/README): precision =
/// |sel ∩ mask| / |sel| (0 for an empty selection), recall = |sel ∩ core| / |core| (1 for an
/// empty core). All three are U8 masks, set where >= 128.
struct SelectionScores {
    double precision = 0, recall = 0;
};
SelectionScores scoreSelection(ConstImageView sel, ConstImageView mask, ConstImageView core);

/// Files in a folder, sorted.
std::vector<fs::path> listFiles(const fs::path& dir);

}  // namespace tl::test

#define EXPECT_IMAGES_NEAR(a, b, tol) EXPECT_TRUE(::tl::test::imagesNear((a), (b), (tol)))
#define SKIP_WITHOUT_SHARED_DATA()                                                            \
    do {                                                                                      \
        if (::tl::test::sharedDataDir().empty()) GTEST_SKIP() << "../shared/data is absent"; \
    } while (0)
