#include "motionblur/segmentation.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

namespace tl::motionblur {

namespace {

std::vector<vision::Scribble> scribblesFor(const LayerInput& in, int layer) {
    std::vector<vision::Scribble> out;
    for (const LayerScribble& s : in.scribbles) {
        vision::Scribble v;
        v.points = s.points;
        v.widthPx = s.widthPx;
        v.label = s.label >= layer ? vision::ScribbleLabel::Foreground : vision::ScribbleLabel::Background;
        out.push_back(std::move(v));
    }
    return out;
}

/// Pixels covered by half or more by a scribble of label `lo` ≤ label ≤ `hi`, as 0/255.
cv::Mat scribbleCover(const LayerInput& in, int W, int H, int lo, int hi) {
    Image cover(W, H, 1, PixelType::Float);
    for (const LayerScribble& s : in.scribbles)
        if (s.label >= lo && s.label <= hi) drawStroke(cover.view(), s.points, s.widthPx);
    cv::Mat out;
    cv::compare(toMat(cover.view()), 0.5, out, cv::CMP_GE);
    return out;
}

cv::Mat backgroundScribbles(const LayerInput& in, int W, int H) { return scribbleCover(in, W, H, 0, 0); }

/// Drop the components of `layer` that no scribble labelled k or higher touches.
void keepScribbledComponents(cv::Mat& layer, const LayerInput& in, int k) {
    cv::Mat marks = scribbleCover(in, layer.cols, layer.rows, k, 4);
    cv::Mat ids;
    int n = cv::connectedComponents(layer, ids, 8, CV_32S);
    std::vector<bool> keep(n, false);
    for (int y = 0; y < ids.rows; ++y) {
        const int* id = ids.ptr<int>(y);
        const std::uint8_t* m = marks.ptr<std::uint8_t>(y);
        for (int x = 0; x < ids.cols; ++x)
            if (m[x] && id[x] > 0) keep[id[x]] = true;
    }
    for (int y = 0; y < ids.rows; ++y) {
        const int* id = ids.ptr<int>(y);
        std::uint8_t* l = layer.ptr<std::uint8_t>(y);
        for (int x = 0; x < ids.cols; ++x)
            if (id[x] > 0 && !keep[id[x]]) l[x] = 0;
    }
}

PixelRect boundsOf(const cv::Mat& mask) {
    cv::Rect r = cv::boundingRect(mask);
    return {r.x, r.y, r.x + r.width, r.y + r.height};
}

}  // namespace

namespace {

/// segmentLayers with layer 1's GrabCut mask given (from a session) when `layer1` is set.
Expected<Image> segmentLayersWith(const LayerInput& in, const cv::Mat* layer1, Progress& progress);

}  // namespace

Expected<Image> segmentLayers(const LayerInput& in, Progress& progress) { return segmentLayersWith(in, nullptr, progress); }

namespace {

Expected<Image> segmentLayersWith(const LayerInput& in, const cv::Mat* layer1, Progress& progress) {
    const int W = in.photo.width(), H = in.photo.height();
    Image labels(W, H, 1, PixelType::U8);
    cv::Mat lab = toMat(labels.view());
    cv::Mat previous;  // layer k − 1 as 0/255
    for (int k = 1; k <= 4; ++k) {
        cv::Mat layer;
        const Image& imported = in.importedMasks[k - 1];
        if (!imported.empty()) {
            Image f = convert(imported.view(), PixelType::Float);
            cv::compare(toMat(f.view()), 0.5, layer, cv::CMP_GT);
        } else {
            bool wanted = false;
            for (const LayerScribble& s : in.scribbles) wanted |= s.label >= k;
            if (k == 1) wanted |= in.rect.has_value();
            if (!wanted) {
                previous.release();
                continue;
            }
            vision::SegmentationInput si;
            si.image = in.photo;
            si.scribbles = scribblesFor(in, k);
            if (k == 1) {
                si.rect = in.rect.value_or(PixelRect{0, 0, W, H});
            } else {
                if (previous.empty() || cv::countNonZero(previous) == 0) continue;
                PixelRect b = boundsOf(previous);
                si.rect = {std::max(b.x0 - 1, 0), std::max(b.y0 - 1, 0), std::min(b.x1 + 1, W), std::min(b.y1 + 1, H)};
            }
            if (k == 1 && layer1) {
                layer = layer1->clone();
            } else {
                auto r = vision::segment(si, in.params, progress);
                if (!r) {
                    if (r.error().kind == ErrorKind::Cancelled) return r.error();
                    return Error::badInput("segmenting layer " + std::to_string(k) + ": " + r.error().message);
                }
                layer = toMat(r->mask.view()).clone();
            }
            if (k > 1) {
                cv::bitwise_and(layer, previous, layer);
                keepScribbledComponents(layer, in, k);
            }
            if (in.edgeGrowPx > 0) {
                cv::Mat grown;
                cv::dilate(layer, grown, cv::getStructuringElement(cv::MORPH_ELLIPSE,
                                                                   {2 * in.edgeGrowPx + 1, 2 * in.edgeGrowPx + 1}));
                // Only into what lies behind (lower labels), never past a background scribble.
                cv::Mat behind = lab < k;
                cv::bitwise_and(grown, behind, grown);
                cv::bitwise_and(grown, ~backgroundScribbles(in, W, H), grown);
                cv::bitwise_or(layer, grown, layer);
            }
        }
        lab.setTo(k, layer);
        previous = layer;
        if (!progress.step("layers", k, 4)) return Error::cancelled();
    }
    return labels;
}

vision::SegmentationInput layer1Input(const LayerInput& in) {
    vision::SegmentationInput si;
    si.image = in.photo;
    si.scribbles = scribblesFor(in, 1);
    si.rect = in.rect.value_or(PixelRect{0, 0, in.photo.width(), in.photo.height()});
    return si;
}

bool layer1Segmented(const LayerInput& in) {
    return in.importedMasks[0].empty() && (in.rect.has_value() || !in.scribbles.empty());
}

}  // namespace

Expected<LayeredSegmentation> LayeredSegmentation::start(const LayerInput& in, Progress& progress) {
    LayeredSegmentation s;
    s.m_photo = Image::copyOf(in.photo);
    s.m_in.rect = in.rect;
    s.m_in.scribbles = in.scribbles;
    for (int k = 0; k < 4; ++k)
        if (!in.importedMasks[k].empty()) s.m_in.importedMasks[k] = in.importedMasks[k].clone();
    s.m_in.params = in.params;
    s.m_in.edgeGrowPx = in.edgeGrowPx;
    s.m_in.photo = s.m_photo.view();
    if (layer1Segmented(s.m_in)) {
        auto session = vision::InteractiveSegmentation::start(layer1Input(s.m_in), s.m_in.params, progress);
        if (!session)
            return session.error().kind == ErrorKind::Cancelled ? session.error()
                                                                : Error::badInput("segmenting layer 1: " + session.error().message);
        s.m_layer1Iterations = session->result().stats.coarseIterations;
        s.m_layer1.emplace(std::move(*session));
    }
    if (Status st = s.update(progress); !st) return st.error();
    return s;
}

Status LayeredSegmentation::update(Progress& progress) {
    cv::Mat l1;
    if (m_layer1) l1 = toMat(m_layer1->result().mask.view());
    auto labels = segmentLayersWith(m_in, m_layer1 ? &l1 : nullptr, progress);
    if (!labels) return labels.error();
    m_labels = std::move(*labels);
    return {};
}

Status LayeredSegmentation::addScribble(const LayerScribble& s, Progress& progress) {
    if (s.points.size() < 2 || !(s.widthPx > 0.0f))
        return Error::badInput("a scribble needs two points or more and a positive width.");
    m_in.scribbles.push_back(s);
    if (m_layer1) {
        vision::Scribble v{s.points, s.widthPx, s.label >= 1 ? vision::ScribbleLabel::Foreground : vision::ScribbleLabel::Background};
        auto r = m_layer1->addScribble(v, progress);
        if (!r) {
            m_in.scribbles.pop_back();
            return r.error();
        }
        m_layer1Iterations = r->stats.coarseIterations;
    }
    // A deeper layer that fails keeps the scribble (layer 1's session has it) and the old labels.
    return update(progress);
}

Components layerComponents(ConstImageView labels) {
    Components c;
    cv::Mat lab = toMat(labels);
    c.ids = cv::Mat(lab.size(), CV_32S, cv::Scalar(-1));
    for (int k = 1; k <= 4; ++k) {
        cv::Mat m = lab == k;
        if (cv::countNonZero(m) == 0) continue;
        cv::Mat ids, stats, centroids;
        int n = cv::connectedComponentsWithStats(m, ids, stats, centroids, 8, CV_32S);
        int base = static_cast<int>(c.list.size());
        for (int i = 1; i < n; ++i) {
            Component comp;
            comp.layer = k;
            comp.area = stats.at<int>(i, cv::CC_STAT_AREA);
            int x = stats.at<int>(i, cv::CC_STAT_LEFT), y = stats.at<int>(i, cv::CC_STAT_TOP);
            comp.bounds = {x, y, x + stats.at<int>(i, cv::CC_STAT_WIDTH), y + stats.at<int>(i, cv::CC_STAT_HEIGHT)};
            comp.centre = {float(centroids.at<double>(i, 0)) + 0.5f, float(centroids.at<double>(i, 1)) + 0.5f};
            c.list.push_back(comp);
        }
        for (int y = 0; y < ids.rows; ++y) {
            const int* s = ids.ptr<int>(y);
            int* d = c.ids.ptr<int>(y);
            for (int x = 0; x < ids.cols; ++x)
                if (s[x] > 0) d[x] = base + s[x] - 1;
        }
    }
    return c;
}

int componentAt(const Components& c, int layer, glm::vec2 p, int searchPx) {
    int px = static_cast<int>(std::floor(p.x)), py = static_cast<int>(std::floor(p.y));
    int best = -1;
    long bestD = std::numeric_limits<long>::max();
    for (int y = std::max(py - searchPx, 0); y <= std::min(py + searchPx, c.ids.rows - 1); ++y)
        for (int x = std::max(px - searchPx, 0); x <= std::min(px + searchPx, c.ids.cols - 1); ++x) {
            int id = c.ids.at<int>(y, x);
            if (id < 0 || c.list[id].layer != layer) continue;
            long d = long(x - px) * (x - px) + long(y - py) * (y - py);
            if (d < bestD) {
                bestD = d;
                best = id;
            }
        }
    return best;
}

}  // namespace tl::motionblur
