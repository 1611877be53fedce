// Fuzz target: the retime mode's project loader (retime/document.h). The input is a project
// file; parseDocument and readRetimeDocument give a document or a clear error, and a document's
// coordinates are checked against a small frame as a render checks them.
#include "retime/document.h"
#include "fuzz/fuzz_support.h"

namespace tl::fuzz {

int fuzzOne(const std::uint8_t* data, std::size_t size) {
    return fuzzProject(data, size, retime::readRetimeDocument, retime::checkCoordinatesInFrame);
}

}  // namespace tl::fuzz
