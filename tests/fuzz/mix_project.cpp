// Fuzz target: the mix mode's project loader (mix/document.h). The input is a project
// file; parseDocument and readMixDocument give a document or a clear error. (Its
// coordinates are checked against the media by the render, which this target does not run.)
#include "mix/document.h"
#include "fuzz/fuzz_support.h"

namespace tl::fuzz {

int fuzzOne(const std::uint8_t* data, std::size_t size) {
    return fuzzProject(data, size, mix::readMixDocument, noFrameCheck);
}

}  // namespace tl::fuzz
