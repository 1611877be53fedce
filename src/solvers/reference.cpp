#include "solvers/reference.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

// The benchmarks build this file without Eigen's include folder on their path.
#if __has_include(<Eigen/SparseCholesky>)
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#else
#include <eigen3/Eigen/SparseCholesky>
#include <eigen3/Eigen/SparseCore>
#endif

#include "core/geometry/raster.h"
#include "solvers/diffusion.h"

namespace tl::solvers {

Expected<Image> referenceDiffuse(ConstImageView mask, ConstImageView constraints, double epsilon) {
    if (mask.channels() != 1 || mask.width() != constraints.width() || mask.height() != constraints.height() ||
        constraints.channels() < 1 || constraints.channels() > 4)
        return Error::internal("solvers::referenceDiffuse needs a 1-channel mask and 1-4 constraint channels of one size");
    const int w = constraints.width(), h = constraints.height(), ch = constraints.channels();
    Image out = convert(constraints, PixelType::Float);
    const std::vector<std::uint8_t> fixed = constraintMap(mask);
    std::vector<int> index(std::size_t(w) * h, -1);
    int n = 0;
    for (std::size_t i = 0; i < index.size(); ++i)
        if (!fixed[i]) index[i] = n++;
    if (n == 0) return out;

    std::vector<Eigen::Triplet<double>> triplets;
    triplets.reserve(std::size_t(n) * 5);
    Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(n, ch);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const int p = index[std::size_t(y) * w + x];
            if (p < 0) continue;
            int count = 0;
            auto neighbour = [&](int qx, int qy) {
                ++count;
                const int q = index[std::size_t(qy) * w + qx];
                if (q >= 0)
                    triplets.emplace_back(p, q, -1.0);
                else
                    for (int c = 0; c < ch; ++c) rhs(p, c) += out.at<float>(qx, qy, c);
            };
            if (x > 0) neighbour(x - 1, y);
            if (x < w - 1) neighbour(x + 1, y);
            if (y > 0) neighbour(x, y - 1);
            if (y < h - 1) neighbour(x, y + 1);
            triplets.emplace_back(p, p, double(count) + epsilon);
        }
    Eigen::SparseMatrix<double> A(n, n);
    A.setFromTriplets(triplets.begin(), triplets.end());
    triplets = {};
    Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(A);
    if (solver.info() != Eigen::Success)
        return Error::internal("solvers::referenceDiffuse: the factorization failed (a free region without constraints?)");
    const Eigen::MatrixXd u = solver.solve(rhs);
    if (solver.info() != Eigen::Success) return Error::internal("solvers::referenceDiffuse: the solve failed");
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const int p = index[std::size_t(y) * w + x];
            if (p >= 0)
                for (int c = 0; c < ch; ++c) out.at<float>(x, y, c) = float(u(p, c));
        }
    return out;
}

DiffusionProblem paperTestPattern(int width, int height, int channels) {
    DiffusionProblem p;
    p.mask = Image(width, height, 1, PixelType::U8);
    p.constraints = Image(width, height, channels, PixelType::Float);
    const float W = float(width), H = float(height), s = float(std::min(width, height));
    auto at = [&](float x, float y) { return glm::vec2(x * W, y * H); };
    auto paint = [&](const Image& cover, const float (&value)[4]) {
        for (int y = 0; y < height; ++y)
            for (int x = 0; x < width; ++x)
                if (cover.at<float>(x, y) > 0.5f) {
                    p.mask.at<std::uint8_t>(x, y) = 255;
                    for (int c = 0; c < channels; ++c) p.constraints.at<float>(x, y, c) = value[c];
                }
    };
    // A thick line of value 0 (the text's black constraint).
    const std::vector<glm::vec2> line = {at(0.08f, 0.12f), at(0.30f, 0.20f), at(0.45f, 0.10f)};
    paint(strokeMask(width, height, line, 0.025f * s), {0.0f, 0.0f, 0.0f, 0.0f});
    // A thick closed loop (blue) around a filled lasso (red): the enclosed region.
    std::vector<glm::vec2> loop;
    for (int k = 0; k <= 48; ++k) {
        const float t = 6.2831853f * float(k) / 48.0f;
        loop.push_back(glm::vec2(0.36f * W + 0.20f * s * std::cos(t), 0.60f * H + 0.20f * s * std::sin(t)));
    }
    paint(strokeMask(width, height, loop, 0.025f * s), {0.1f, 0.2f, 1.0f, 0.6f});
    std::vector<glm::vec2> inner;
    for (int k = 0; k < 24; ++k) {
        const float t = 6.2831853f * float(k) / 24.0f, r = (0.10f + 0.03f * std::cos(3.0f * t)) * s;
        inner.push_back(glm::vec2(0.36f * W + r * std::cos(t), 0.60f * H + r * std::sin(t)));
    }
    paint(lassoMask(width, height, inner), {1.0f, 0.1f, 0.0f, 0.2f});
    // A filled lasso (green) a few pixels to the right of the loop.
    const float gx = 0.36f * W + 0.20f * s + 0.0125f * s + 0.012f * s;  // loop's outer edge + a gap
    const std::vector<glm::vec2> green = {glm::vec2(gx, 0.45f * H), glm::vec2(gx + 0.25f * s, 0.40f * H),
                                          glm::vec2(gx + 0.30f * s, 0.75f * H), glm::vec2(gx + 0.02f * s, 0.80f * H),
                                          glm::vec2(gx, 0.62f * H)};
    paint(lassoMask(width, height, green), {0.0f, 1.0f, 0.3f, 0.9f});
    return p;
}

}  // namespace tl::solvers
