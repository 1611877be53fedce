// The libFuzzer entry point of a fuzz program (TL_BUILD_FUZZ): the target's fuzzOne.
#include "fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    return tl::fuzz::fuzzOne(data, size);
}
