#pragma once
// Anti-aliased rasterization of strokes and lassos into masks (1-channel images of any sample
// type; U8 and Float are the usual ones). Coordinates are pixels: pixel (i, j) covers
// [i, i+1) × [j, j+1) and its centre is (i + 0.5, j + 0.5). Drawing combines with what the mask
// holds by max(dst, value · coverage), so several shapes drawn into one mask give their union,
// and only the shape's bounding box (clipped to the image) is read or written: cost is
// proportional to the shape, not to the image (a 4K mask with a short stroke costs the stroke).
//
// Stroke (a thick polyline, round caps and joins): with r = width / 2 and d the distance from
// the pixel centre to the nearest segment,
//     coverage = clamp(min(2r, r + 0.5 − d), 0, 1)
// the exact box-filtered coverage of a straight band of width 2r seen across its edge: a 1 px
// linear ramp centred on the edge, full inside; bands thinner than a pixel get a peak of 2r, so
// the sum across a line is its width whatever the width. Summed over a straight stroke of length
// L it is w·L + π r² (two half-disc caps) + π/12 (the ramp at the caps' curvature).
//
// Lasso (a closed polygon; the last point joins the first): even-odd or nonzero winding. Each
// pixel row is sampled on 16 sub-scanlines at y = j + (s + 0.5)/16; on each, the inside
// intervals are found exactly from the edge crossings and spread over the pixels by their exact
// horizontal overlap. Coverage is thus exact horizontally and a 16-point midpoint rule
// vertically: vertical edges are exact, near-horizontal ones have 1/16 steps, and the area of a
// shape is right to well under 0.1 % for shapes a few pixels across or more.
//
// Degenerate input draws nothing: no points, one stroke point, width <= 0, fewer than three
// lasso points, a non-finite coordinate, or a mask that is not 1-channel.
#include <span>

#include <glm/vec2.hpp>

#include "core/image/image.h"

namespace tl {

enum class FillRule { EvenOdd, NonZero };

/// A pixel rectangle [x0, x1) × [y0, y1); empty when x1 <= x0 or y1 <= y0.
struct PixelRect {
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
    bool empty() const { return x1 <= x0 || y1 <= y0; }
    int width() const { return empty() ? 0 : x1 - x0; }
    int height() const { return empty() ? 0 : y1 - y0; }
    bool operator==(const PixelRect&) const = default;
};

/// The pixels a stroke can touch, clipped to a width × height image.
PixelRect strokeBounds(std::span<const glm::vec2> points, float widthPx, int width, int height);
/// The pixels a lasso can touch, clipped to a width × height image.
PixelRect lassoBounds(std::span<const glm::vec2> polygon, int width, int height);

/// dst = max(dst, value · coverage) for a stroke through `points` of width `widthPx`.
void drawStroke(ImageView dst, std::span<const glm::vec2> points, float widthPx, float value = 1.0f);

/// dst = max(dst, value · coverage) for the polygon `polygon` filled by `rule`.
void fillLasso(ImageView dst, std::span<const glm::vec2> polygon, FillRule rule = FillRule::NonZero,
               float value = 1.0f);

/// A new width × height 1-channel mask of `type` holding one stroke.
Image strokeMask(int width, int height, std::span<const glm::vec2> points, float widthPx,
                 PixelType type = PixelType::Float);

/// A new width × height 1-channel mask of `type` holding one filled lasso.
Image lassoMask(int width, int height, std::span<const glm::vec2> polygon,
                FillRule rule = FillRule::NonZero, PixelType type = PixelType::Float);

/// Shoelace area of a closed polygon (positive for either orientation), pixels².
double polygonArea(std::span<const glm::vec2> polygon);

}  // namespace tl
