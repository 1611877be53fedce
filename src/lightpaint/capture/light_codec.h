#pragma once
// How a capture bundle stores one lighting image L_i (bundle version 2): a reduced-precision
// encoding of its linear values, predicted from the left neighbour and compressed with zstd in
// bands of rows. Version 1 stored raw IEEE halves: 6 bytes per pixel, 22 GB per minute of 1080p
// at 30 fps; this is about a quarter to a tenth of that (docs/lightpaint.md, "The bundle and
// memory", has the measured sizes, speeds and errors).
//
// Quantization (linear units of one frame's exposure, per sample, sign kept):
//   |v| < 2^(s+m):  v̂ = round(v / 2^s) · 2^s                 (uniform, step 2^s: the noise floor)
//   |v| ≥ 2^(s+m):  v̂ = v rounded to m mantissa bits           (relative error ≤ 2^−(m+1))
// (ties away from zero), m = mantissa bits (6: ≤ 0.39 % relative error, under half an 8-bit code of the capture at every
// level up to white), s = the noise-floor step: the largest power of two ≤ the image's own noise
// σ (estimated from the median absolute second difference of horizontal neighbours), clamped to
// [2^−16, 2^−8]. Rounding to a step of σ or less adds at most σ²/12 of variance: the capture's
// noise grows by 4 % RMS or less, wherever it is (the relit strokes' measured error is in
// docs/lightpaint.md). Every v̂ is exactly a half, so decoding gives what version 1 stored, less
// the quantization. NaN is stored as 0, |v| above the largest m-bit value ≤ 65504 (the largest
// half) as that value, signed.
//
// The quantized value is an index n (n·2^s below the floor, the m-bit float's position above:
// monotonic, |n| < 2^14). Each row, per channel, stores n − n_left (the first pixel: n) zigzagged
// to 16 bits; a band of `bandRows` rows is the low bytes, then the high bytes, as one zstd frame
// with its content checksum. Decoding is zstd, a prefix sum and a table look-up per sample; bands
// decode in parallel.
//
// File (.tll, little-endian):
//   "TLLI" u16 format = 1, u16 channels = 3, u32 width, u32 height, u8 mantissa bits,
//   i8 step log2, u16 band rows, u32 band count, u64 FNV-1a of the bytes before it, then
//   u32 compressed size per band, u64 FNV-1a of that table, then the bands, back to back.
// A damaged file is an error naming it, never other pixels: the header and table are checked on
// open (and the file's size against them), each band's zstd checksum when it is decoded.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/image/image.h"

namespace tl::lightpaint {

struct LightCodecParams {
    int mantissaBits = 6;        // 3–8
    float noiseFraction = 1.0f;  // the floor step is at most this fraction of the noise σ
    int minStepLog2 = -16, maxStepLog2 = -8;
    int bandRows = 32;
    int zstdLevel = 3;
};

/// The noise σ of a lighting image: median |v(x+1) − 2v(x) + v(x−1)| / (0.6745 √6) over every
/// channel of every fourth row (the light's smooth gradients cancel in the second difference; its
/// edges are too few to move the median). 0 for a noise-free image.
float estimateLightNoise(ConstImageView rgb);

/// The floor step (log2) the encoder uses for an image of noise σ.
int floorStepLog2(float sigma, const LightCodecParams& p = {});

/// v quantized as the encoder would with (mantissa bits, step log2): what decoding gives back.
float quantizeLightValue(float v, int mantissaBits, int stepLog2);

/// The file bytes of one lighting image (Float or Half, 3 channels).
std::vector<std::uint8_t> encodeLightImage(ConstImageView rgb, const LightCodecParams& p = {});

/// A lighting file's header and band table, checked.
struct LightFileLayout {
    int width = 0, height = 0;
    int mantissaBits = 0, stepLog2 = 0, bandRows = 0;
    std::vector<std::size_t> bandOffset, bandBytes;
};

/// Parses and checks a file's header and table: its size, width and height must match. Errors
/// name `name` and say to prepare again.
Expected<LightFileLayout> readLightLayout(std::span<const std::uint8_t> file, int width, int height,
                                          const std::string& name);

/// Decodes into `out` (Half RGB, the layout's size). A band that fails to decompress, whose
/// checksum or size is wrong, or whose values run out of range is an error naming `name`.
Status decodeLightImage(std::span<const std::uint8_t> file, const LightFileLayout& layout, ImageView out,
                        const std::string& name);

}  // namespace tl::lightpaint
