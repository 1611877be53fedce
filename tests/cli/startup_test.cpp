// Start-up: what each kind of command loads (docs/architecture.md, "Start-up"). The dynamic
// loader's own trace (LD_DEBUG=files) lists every library a run opens.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <string>

#include "cli/cli_support.h"
#include "cli/commands.h"
#include "core/document/document.h"
#include "support/test_support.h"

namespace tl {

namespace {
/// stdout of a timelight run, or the loader's trace (stderr) with `trace`.
std::string capture(const std::string& args, bool trace) {
    std::string cmd = "env -u DISPLAY -u WAYLAND_DISPLAY QT_QPA_PLATFORM= ";
    cmd += trace ? "LD_DEBUG=files " : "";
    cmd += TL_EXE;
    cmd += " " + args + (trace ? " 2>&1 >/dev/null" : " 2>/dev/null");
    std::string out;
    FILE* p = popen(cmd.c_str(), "r");
    if (!p) return out;
    std::array<char, 4096> buf;
    while (std::fgets(buf.data(), buf.size(), p)) out += buf.data();
    pclose(p);
    return out;
}
/// Whether the trace shows a library whose file name starts with `library` being opened: the
/// loader writes "file=/path/to/libQt6Core.so.6 [0];  needed by ..." for each.
bool loads(const std::string& trace, const std::string& library) {
    for (std::size_t at = trace.find("file="); at != std::string::npos; at = trace.find("file=", at + 1)) {
        const std::size_t end = trace.find_first_of(" \n", at);
        const std::string path = trace.substr(at + 5, end - at - 5);
        const std::size_t slash = path.rfind('/');
        if (path.compare(slash == std::string::npos ? 0 : slash + 1, library.size(), library) == 0) return true;
    }
    return false;
}
int libraryCount(const std::string& trace) {
    int n = 0;
    for (std::size_t at = trace.find("calling init:"); at != std::string::npos; at = trace.find("calling init:", at + 1)) ++n;
    return n;
}
}  // namespace

TEST(Startup, HelpIsTheEnginesHelp) {
    EXPECT_EQ(capture("--help", false), cli::helpText());
}

TEST(Startup, HelpAndVersionLoadNoLibraryButTheCRuntime) {
    for (const char* args : {"--help", "--version"}) {
        const std::string trace = capture(args, true);
        EXPECT_FALSE(loads(trace, "libtimelight-engine")) << args;
        EXPECT_FALSE(loads(trace, "libstdc++")) << args;
        EXPECT_LE(libraryCount(trace), 2) << args << "\n" << trace;  // libc and the loader
    }
}

TEST(Startup, RenderLoadsNeitherQtNorOpenImageIO) {
    test::ScratchDir dir;
    writeClip(dir);  // 16-bit PNG frames
    ASSERT_TRUE(saveDocument(dir.file("mix.json"), "mix", {{"input", {{"path", "in_%03d.png"}}}, {"window", 4}, {"step", 4}}).ok());
    for (const char* out : {"still.png", "seq_%03d.png", "seq_%03d.exr"}) {
        const std::string trace = capture("render " + q(dir.file("mix.json")) + " -o " + q(dir.file(out)) + " --quiet --gpu none", true);
        EXPECT_TRUE(loads(trace, "libtimelight-engine")) << out;
        EXPECT_FALSE(loads(trace, "libQt6")) << out;
        EXPECT_FALSE(loads(trace, "libOpenImageIO")) << out;
        EXPECT_FALSE(loads(trace, "libtimelight-studio")) << out;
    }
    EXPECT_TRUE(std::filesystem::exists(dir.file("seq_005.exr")));
}

TEST(Startup, TiffOutputLoadsTheOpenImageIOModule) {
    test::ScratchDir dir;
    writeClip(dir);
    ASSERT_TRUE(saveDocument(dir.file("mix.json"), "mix", {{"input", {{"path", "in_%03d.png"}}}, {"window", 24}, {"step", 24}}).ok());
    const std::string trace = capture("render " + q(dir.file("mix.json")) + " -o " + q(dir.file("still.tif")) + " --quiet --gpu none", true);
    EXPECT_TRUE(loads(trace, "libtimelight-oiio")) << trace.substr(0, 2000);
    EXPECT_FALSE(loads(trace, "libQt6"));
    auto back = readImage(dir.file("still.tif"));
    ASSERT_TRUE(back.ok()) << back.error().message;
    EXPECT_EQ(back->width(), 96);
}

TEST(Startup, StudioWithoutADisplayLoadsNoQt) {
    const std::string trace = capture("", true);
    EXPECT_FALSE(loads(trace, "libQt6"));
    CliRun r = timelight("", true);
    EXPECT_EQ(r.status, 2);
    EXPECT_NE(r.err.find("no display"), std::string::npos) << r.err;
}

TEST(Startup, OutputSettingsAreCheckedWithTheirPointer) {
    test::ScratchDir dir;
    writeClip(dir);
    ASSERT_TRUE(saveDocument(dir.file("bad.json"), "mix",
                             {{"input", {{"path", "in_%03d.png"}}}, {"window", 4}, {"output_settings", {{"png_level", 12}}}})
                    .ok());
    CliRun r = timelight("render " + q(dir.file("bad.json")) + " -o " + q(dir.file("o.png")) + " --quiet");
    EXPECT_EQ(r.status, 1);
    EXPECT_NE(r.err.find("/output_settings/png_level must be a whole number from 0 to 9"), std::string::npos) << r.err;
    ASSERT_TRUE(saveDocument(dir.file("bad2.json"), "mix",
                             {{"input", {{"path", "in_%03d.png"}}}, {"window", 4}, {"output_settings", {{"exr_compression", "zlib"}}}})
                    .ok());
    r = timelight("render " + q(dir.file("bad2.json")) + " -o " + q(dir.file("o.exr")) + " --quiet");
    EXPECT_EQ(r.status, 1);
    EXPECT_NE(r.err.find("/output_settings/exr_compression must be one of"), std::string::npos) << r.err;
}

TEST(Startup, PngLevelChangesTheFileNotThePixels) {
    test::ScratchDir dir;
    writeClip(dir);
    std::uintmax_t sizes[2] = {};
    Image first;
    for (int i = 0; i < 2; ++i) {
        const int level = i == 0 ? 0 : 9;
        const std::string project = dir.file("l" + std::to_string(level) + ".json");
        ASSERT_TRUE(saveDocument(project, "mix",
                                 {{"input", {{"path", "in_%03d.png"}}}, {"window", 4}, {"output_settings", {{"png_level", level}}}})
                        .ok());
        const std::string out = dir.file("o" + std::to_string(level) + ".png");
        ASSERT_EQ(timelight("render " + q(project) + " -o " + q(out) + " --quiet --gpu none").status, 0);
        sizes[i] = std::filesystem::file_size(out);
        auto img = readImage(out);
        ASSERT_TRUE(img.ok());
        if (i == 0) first = std::move(*img);
        else EXPECT_TRUE(identical(first.view(), img->view()));
    }
    EXPECT_GT(sizes[0], sizes[1]);  // level 0 stores
}

}  // namespace tl
