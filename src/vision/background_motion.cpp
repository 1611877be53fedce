#include "vision/background_motion.h"

#include <cmath>
#include <vector>

#include <opencv2/calib3d.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "vision/flow.h"

namespace tl::vision {

namespace {

constexpr int kLkHalfWindow = 10;

std::string sizeText(ConstImageView v) { return std::to_string(v.width()) + "x" + std::to_string(v.height()); }

Expected<Image> greyOf(ConstImageView v) {
    if (v.type() == PixelType::U8 && v.channels() == 1) return Image::copyOf(v);
    return flowGrey(v);
}

// 255 where features may be taken (background), 0 on the grown objects; all 255 without a mask.
Expected<cv::Mat> backgroundMask(ConstImageView mask, int w, int h, int margin, const char* which) {
    cv::Mat bg(h, w, CV_8U, cv::Scalar(255));
    if (mask.empty()) return bg;
    if (mask.width() != w || mask.height() != h || mask.channels() != 1 ||
        (mask.type() != PixelType::U8 && mask.type() != PixelType::Float))
        return Error::badInput(std::string("estimateBackgroundMotion: ") + which + " must be a 1-channel U8 or float " +
                               std::to_string(w) + "x" + std::to_string(h) + " image; got " + sizeText(mask) + " with " +
                               std::to_string(mask.channels()) + " channels of " + pixelTypeName(mask.type()) + ".");
    cv::Mat object;
    if (mask.type() == PixelType::U8) object = toMat(mask) > 0;
    else object = toMat(mask) > 0.5f;
    if (margin > 0)
        cv::dilate(object, object, cv::getStructuringElement(cv::MORPH_ELLIPSE, {2 * margin + 1, 2 * margin + 1}));
    bg.setTo(0, object);
    return bg;
}

bool onBackground(const cv::Mat& bg, cv::Point2f p) {
    const int x = int(std::lround(p.x)), y = int(std::lround(p.y));
    return x >= 0 && y >= 0 && x < bg.cols && y < bg.rows && bg.at<std::uint8_t>(y, x) != 0;
}

struct Fit {
    cv::Matx33d h = cv::Matx33d::eye();
    int matches = 0, inliers = 0;
    double rms = 0.0;
    bool ok = false;
};

Fit fitHomography(const std::vector<cv::Point2f>& pa, const std::vector<cv::Point2f>& pb, double threshold) {
    Fit f;
    f.matches = int(pa.size());
    if (pa.size() < 4) return f;
    std::vector<std::uint8_t> inl;
    cv::Mat h = cv::findHomography(pa, pb, cv::RANSAC, threshold, inl, 4000, 0.999);
    if (h.empty()) return f;
    h /= h.at<double>(2, 2);
    f.h = cv::Matx33d(h);
    double sum = 0.0;
    for (std::size_t i = 0; i < pa.size(); ++i) {
        if (!inl[i]) continue;
        const cv::Vec3d q = f.h * cv::Vec3d(pa[i].x, pa[i].y, 1.0);
        const double dx = q[0] / q[2] - pb[i].x, dy = q[1] / q[2] - pb[i].y;
        sum += dx * dx + dy * dy;
        ++f.inliers;
    }
    f.rms = f.inliers ? std::sqrt(sum / f.inliers) : 0.0;
    f.ok = true;
    return f;
}

}  // namespace

Expected<BackgroundMotion> estimateBackgroundMotion(ConstImageView a, ConstImageView b, ConstImageView maskA,
                                                    ConstImageView maskB, const BackgroundMotionParams& p,
                                                    Progress& progress) {
    if (a.width() != b.width() || a.height() != b.height() || a.empty())
        return Error::badInput("estimateBackgroundMotion: needs two frames of one size; got " + sizeText(a) + " and " +
                               sizeText(b) + ".");
    const int w = a.width(), h = a.height();
    if (!progress.step("background motion", 0, 3)) return Error::cancelled();
    auto ga = greyOf(a);
    if (!ga) return ga.error();
    auto gb = greyOf(b);
    if (!gb) return gb.error();
    auto bgA = backgroundMask(maskA, w, h, p.maskMarginPx, "maskA");
    if (!bgA) return bgA.error();
    auto bgB = backgroundMask(maskB, w, h, p.maskMarginPx, "maskB");
    if (!bgB) return bgB.error();
    const cv::Mat ma = toMat(ga->view()), mb = toMat(gb->view());

    // 1. ORB matches, ratio test both ways, RANSAC.
    cv::Ptr<cv::ORB> orb = cv::ORB::create(p.maxFeatures);
    std::vector<cv::KeyPoint> ka, kb;
    cv::Mat da, db;
    orb->detectAndCompute(ma, *bgA, ka, da);
    orb->detectAndCompute(mb, *bgB, kb, db);
    std::vector<cv::Point2f> pa, pb;
    if (!da.empty() && !db.empty()) {
        cv::BFMatcher matcher(cv::NORM_HAMMING);
        std::vector<std::vector<cv::DMatch>> ab, ba;
        matcher.knnMatch(da, db, ab, 2);
        matcher.knnMatch(db, da, ba, 2);
        auto passes = [&](const std::vector<cv::DMatch>& m) {
            return !m.empty() && (m.size() < 2 || m[0].distance < p.ratio * m[1].distance);
        };
        for (const auto& m : ab) {
            if (!passes(m)) continue;
            const auto& back = ba[m[0].trainIdx];
            if (!passes(back) || back[0].trainIdx != m[0].queryIdx) continue;
            pa.push_back(ka[m[0].queryIdx].pt);
            pb.push_back(kb[m[0].trainIdx].pt);
        }
    }
    Fit coarse = fitHomography(pa, pb, p.ransacThresholdPx);
    if (!progress.step("background motion", 1, 3)) return Error::cancelled();
    if (!coarse.ok || coarse.inliers < p.minInliers)
        return Error::badInput("estimateBackgroundMotion: only " + std::to_string(coarse.inliers) + " of " +
                               std::to_string(coarse.matches) + " background feature matches agree on one motion (at least " +
                               std::to_string(p.minInliers) + " are needed); the background has too little texture or "
                               "the masks cover most of it.");

    BackgroundMotion r;
    r.homography = coarse.h;
    r.matches = coarse.matches;
    r.inliers = coarse.inliers;
    r.rmsResidualPx = coarse.rms;

    // 2. Sub-pixel refinement: corners tracked by Lucas–Kanade from H's prediction, checked back.
    if (p.refineCorners > 0) {
        // Lucas–Kanade's 21×21 window must not reach into an object either.
        cv::Mat trackA, trackB;
        const cv::Mat window = cv::getStructuringElement(cv::MORPH_RECT, {2 * kLkHalfWindow + 1, 2 * kLkHalfWindow + 1});
        cv::erode(*bgA, trackA, window, {-1, -1}, 1, cv::BORDER_CONSTANT, cv::Scalar(255));
        cv::erode(*bgB, trackB, window, {-1, -1}, 1, cv::BORDER_CONSTANT, cv::Scalar(255));
        std::vector<cv::Point2f> ca;
        cv::goodFeaturesToTrack(ma, ca, p.refineCorners, 0.01, 6, trackA, 5);
        if (!ca.empty()) {
            std::vector<cv::Point2f> cb;
            cv::perspectiveTransform(ca, cb, cv::Mat(coarse.h));
            std::vector<cv::Point2f> back = ca;
            std::vector<std::uint8_t> st1, st2;
            std::vector<float> err;
            const cv::TermCriteria term(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 30, 0.01);
            cv::calcOpticalFlowPyrLK(ma, mb, ca, cb, st1, err, {2 * kLkHalfWindow + 1, 2 * kLkHalfWindow + 1}, 2, term, cv::OPTFLOW_USE_INITIAL_FLOW);
            cv::calcOpticalFlowPyrLK(mb, ma, cb, back, st2, err, {2 * kLkHalfWindow + 1, 2 * kLkHalfWindow + 1}, 2, term, cv::OPTFLOW_USE_INITIAL_FLOW);
            std::vector<cv::Point2f> ra, rb;
            for (std::size_t i = 0; i < ca.size(); ++i) {
                const float dx = back[i].x - ca[i].x, dy = back[i].y - ca[i].y;
                if (st1[i] && st2[i] && dx * dx + dy * dy < 0.25f && onBackground(trackB, cb[i])) {
                    ra.push_back(ca[i]);
                    rb.push_back(cb[i]);
                }
            }
            Fit fine = fitHomography(ra, rb, p.refineThresholdPx);
            if (fine.ok && fine.inliers >= p.minInliers) {
                r.homography = fine.h;
                r.matches = fine.matches;
                r.inliers = fine.inliers;
                r.rmsResidualPx = fine.rms;
                r.refined = true;
            }
        }
    }
    if (!progress.step("background motion", 3, 3)) return Error::cancelled();
    return r;
}

Image alignByHomography(ConstImageView image, const cv::Matx33d& homography, int width, int height, Image* coverage) {
    Image converted;
    ConstImageView src = image;
    if (image.type() != PixelType::Float) {
        converted = convert(image, PixelType::Float);
        src = converted.view();
    }
    Image out(width, height, image.channels(), PixelType::Float);
    cv::Mat dst = toMat(out.view());
    cv::warpPerspective(toMat(src), dst, cv::Mat(homography), {width, height}, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
    if (coverage) {
        *coverage = Image(width, height, 1, PixelType::U8);
        cv::Mat ones(image.height(), image.width(), CV_8U, cv::Scalar(255));
        cv::Mat cov = toMat(coverage->view());
        cv::warpPerspective(ones, cov, cv::Mat(homography), {width, height}, cv::INTER_NEAREST, cv::BORDER_CONSTANT, 0);
    }
    return out;
}

}  // namespace tl::vision
