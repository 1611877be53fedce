// The replay program of a fuzz target (normal build, run by ctest): feeds every file of the
// folders it is given to the target's fuzzOne, in name order. The first folder (the seeds) must
// hold at least one file; the others (tests/corpus/NAME, the inputs that once failed) may be
// absent. A crash, a sanitizer report or a broken promise aborts inside fuzzOne.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

#include "fuzz/fuzz_support.h"

namespace fs = std::filesystem;

int main(int argc, char** argv) {
    if (argc < 2) {
        std::fprintf(stderr, "usage: %s SEEDS_DIR [CORPUS_DIR...]\n", argv[0]);
        return 2;
    }
    std::size_t replayed = 0;
    for (int a = 1; a < argc; ++a) {
        const fs::path dir = argv[a];
        std::error_code ec;
        if (!fs::is_directory(dir, ec)) {
            if (a == 1) {
                std::fprintf(stderr, "replay: no seed folder %s\n", dir.c_str());
                return 1;
            }
            continue;
        }
        std::vector<fs::path> files;
        for (const auto& entry : fs::directory_iterator(dir))
            if (entry.is_regular_file() && entry.path().filename().string().front() != '.') files.push_back(entry.path());
        std::sort(files.begin(), files.end());
        if (a == 1 && files.empty()) {
            std::fprintf(stderr, "replay: the seed folder %s is empty\n", dir.c_str());
            return 1;
        }
        for (const fs::path& f : files) {
            std::ifstream in(f, std::ios::binary);
            std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
            std::fprintf(stderr, "replay: %s (%zu bytes)\n", f.c_str(), bytes.size());
            tl::fuzz::fuzzOne(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
            ++replayed;
        }
    }
    std::printf("replay: %zu inputs, no failure\n", replayed);
    return 0;
}
