// Fuzz target: the motionblur mode's project loader (motionblur/document.h). The input is a project
// file; parseDocument and readMotionBlurDocument give a document or a clear error, and a document's
// coordinates are checked against a small frame as a render checks them.
#include "motionblur/document.h"
#include "fuzz/fuzz_support.h"

namespace tl::fuzz {

int fuzzOne(const std::uint8_t* data, std::size_t size) {
    return fuzzProject(data, size, motionblur::readMotionBlurDocument, motionblur::checkCoordinatesInPhoto);
}

}  // namespace tl::fuzz
