// Fuzz target: the shutter mode's project loader (shutter/document.h). The input is a project
// file; parseDocument and readShutterDocument give a document or a clear error, and a document's
// coordinates are checked against a small frame as a render checks them.
#include "shutter/document.h"
#include "fuzz/fuzz_support.h"

namespace tl::fuzz {

int fuzzOne(const std::uint8_t* data, std::size_t size) {
    return fuzzProject(data, size, shutter::readShutterDocument, shutter::checkCoordinatesInFrame);
}

}  // namespace tl::fuzz
