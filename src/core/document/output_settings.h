#pragma once
// A project's "output_settings", common to every mode: how its outputs are encoded.
//
//   "output_settings": { "png_level": 1, "exr_compression": "zip", "writers": 0 }
//
// png_level: zlib level 0 (store) … 9 of PNG outputs, default 1 (fast; the pixels are the same at
// every level, only size and time differ). exr_compression: none, rle, zips, zip (default), piz,
// pxr24, b44, b44a, dwaa, dwab (all but the last five are lossless). writers: encoder threads of
// an image-sequence output, 0 (default): one per core, at most 8. Every field is optional.
#include "core/document/document.h"
#include "core/io/frame_sink.h"

namespace tl {

Expected<OutputSettings> readOutputSettings(const LoadedDocument& document);

/// FrameSink::open with the document's output settings: how every mode opens its output.
Expected<std::unique_ptr<FrameSink>> openSink(const LoadedDocument& document, const std::string& path, int width,
                                              int height, double fps);

}  // namespace tl
