// The command-line contract, through the real executable: exit codes, messages, chunked renders.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <regex>

#include "core/document/document.h"
#include "core/document/mode_registry.h"
#include "core/io/image_io.h"
#include "cli/cli_support.h"
#include "support/test_support.h"

namespace tl {

TEST(Cli, VersionAndHelp) {
    EXPECT_EQ(timelight("--version").status, 0);
    EXPECT_EQ(timelight("--help").status, 0);
    EXPECT_EQ(timelight("render --help").status, 0);
    // Without a display the bare command (the studio) says so in one line and exits 2.
    CliRun bare = timelight("", true);
    EXPECT_EQ(bare.status, 2);
    EXPECT_NE(bare.err.find("no display to open the studio on"), std::string::npos) << bare.err;
    EXPECT_EQ(std::count(bare.err.begin(), bare.err.end(), '\n'), 1) << bare.err;
    CliRun file = timelight("shot.json", true);
    EXPECT_EQ(file.status, 2);
    EXPECT_NE(file.err.find("timelight render"), std::string::npos) << file.err;
    EXPECT_EQ(timelight("frobnicate").status, 2);
}

TEST(Cli, ModeCommandsDispatchByModeName) {
    EXPECT_EQ(timelight("lightpaint --help").status, 0);
    EXPECT_EQ(timelight("lightpaint prepare --help").status, 0);
    EXPECT_EQ(timelight("retime segment --help").status, 0);
    CliRun none = timelight("retime");
    EXPECT_EQ(none.status, 2);
    EXPECT_NE(none.err.find("segment"), std::string::npos) << none.err;
    CliRun unknown = timelight("lightpaint frobnicate");
    EXPECT_EQ(unknown.status, 2);
    EXPECT_NE(unknown.err.find("prepare"), std::string::npos) << unknown.err;
    CliRun missing = timelight("retime segment " + q("/nonexistent/shot.retime.json") + " --quiet");
    EXPECT_EQ(missing.status, 1) << missing.err;
    EXPECT_EQ(timelight("shutter setup --help").status, 0);
    CliRun noClip = timelight("shutter setup rolling-shutter " + q("/nonexistent/clip.####.exr") + " -o " + q("/nonexistent/p.json"));
    EXPECT_EQ(noClip.status, 1) << noClip.err;
    EXPECT_EQ(timelight("shutter setup rolling-shutter clip.mp4").status, 2);  // no -o
}

TEST(Cli, UsageErrorsExitTwo) {
    test::ScratchDir dir;
    EXPECT_EQ(timelight("render").status, 2);
    EXPECT_EQ(timelight("render p.json").status, 2);                       // no -o
    EXPECT_EQ(timelight("render p.json -o x.png --frames 9-3").status, 2);
    EXPECT_EQ(timelight("render p.json -o x.png --gpu vulkan").status, 2);
    EXPECT_EQ(timelight("render p.json -o x.png --threads 0").status, 2);
    EXPECT_EQ(timelight("render p.json -o x.png --bogus").status, 2);
}

TEST(Cli, BadInputExitsOneWithOneLineNamingTheFile) {
    test::ScratchDir dir;
    CliRun missing = timelight("render " + q(dir.file("none.json")) + " -o " + q(dir.file("x.png")));
    EXPECT_EQ(missing.status, 1);
    EXPECT_NE(missing.err.find("none.json"), std::string::npos);
    EXPECT_EQ(std::count(missing.err.begin(), missing.err.end(), '\n'), 1);

    std::ofstream(dir.file("bad.json")) << "{ \"timelight\": 1, \"mode\": ";
    CliRun bad = timelight("render " + q(dir.file("bad.json")) + " -o " + q(dir.file("x.png")));
    EXPECT_EQ(bad.status, 1);
    EXPECT_NE(bad.err.find("not valid JSON"), std::string::npos);

    std::ofstream(dir.file("alien.json")) << R"({"timelight": 1, "mode": "watercolour"})";
    CliRun alien = timelight("render " + q(dir.file("alien.json")) + " -o " + q(dir.file("x.png")));
    EXPECT_EQ(alien.status, 1);
    EXPECT_NE(alien.err.find("watercolour"), std::string::npos);

    std::ofstream(dir.file("newer.json")) << R"({"timelight": 7, "mode": "mix"})";
    CliRun newer = timelight("render " + q(dir.file("newer.json")) + " -o " + q(dir.file("x.png")));
    EXPECT_EQ(newer.status, 1);
    EXPECT_NE(newer.err.find("newer timelight"), std::string::npos);

    std::ofstream(dir.file("nomedia.json")) << R"({"timelight": 1, "mode": "mix", "input": {"path": "gone.mp4"}})";
    CliRun nomedia = timelight("render " + q(dir.file("nomedia.json")) + " -o " + q(dir.file("x.png")));
    EXPECT_EQ(nomedia.status, 1);
    EXPECT_NE(nomedia.err.find("gone.mp4"), std::string::npos);
    EXPECT_FALSE(std::filesystem::exists(dir.file("x.png")));
}

TEST(Cli, ChunkedRenderIsBitIdenticalToAWholeRender) {
    test::ScratchDir dir;
    writeClip(dir);
    ASSERT_TRUE(saveDocument(dir.file("mix.json"), "mix",
                             {{"input", {{"path", "in_%03d.png"}}}, {"window", 5}, {"step", 1},
                              {"weights", {0.1, 0.4, 1.0, 0.4, 0.1}}})
                    .ok());
    std::filesystem::create_directories(dir.path() / "whole");
    std::filesystem::create_directories(dir.path() / "chunks");
    std::string project = q(dir.file("mix.json"));
    ASSERT_EQ(timelight("render " + project + " -o " + q(dir.file("whole/f_%04d.exr")) + " --threads 1 --quiet").status, 0);
    ASSERT_EQ(timelight("render " + project + " -o " + q(dir.file("chunks/f_%04d.exr")) + " --frames 0-6 --threads 2 --quiet").status, 0);
    ASSERT_EQ(timelight("render " + project + " -o " + q(dir.file("chunks/f_%04d.exr")) + " --frames 7-13 --threads 2 --quiet").status, 0);
    ASSERT_EQ(timelight("render " + project + " -o " + q(dir.file("chunks/f_%04d.exr")) + " --frames 14-19 --threads 1 --quiet --gpu none").status, 0);
    auto whole = test::listFiles(dir.path() / "whole");
    auto chunks = test::listFiles(dir.path() / "chunks");
    ASSERT_EQ(whole.size(), 20u);  // 24 frames, window 5, step 1
    ASSERT_EQ(chunks.size(), 20u);
    for (std::size_t i = 0; i < whole.size(); ++i) {
        EXPECT_EQ(whole[i].filename(), chunks[i].filename());
        auto a = readImage(whole[i].string()), b = readImage(chunks[i].string());
        ASSERT_TRUE(a.ok() && b.ok());
        EXPECT_TRUE(identical(a->view(), b->view())) << whole[i].filename();
    }
}

TEST(Cli, DemoBatchRendersEveryDemoProject) {
    test::ScratchDir dir;
    CliRun r = timelight("demo --batch -o " + q(dir.file("demo")));
    ASSERT_EQ(r.status, 0) << r.err;
    auto still = readImage(dir.file("demo/mix-long-exposure.png"));
    ASSERT_TRUE(still.ok()) << still.error().message;
    EXPECT_EQ(still->width(), 320);
    EXPECT_TRUE(std::filesystem::file_size(dir.file("demo/mix-trail.mp4")) > 1000);
    // Every registered mode contributes at least one demo project, and each is rendered.
    std::smatch m;
    ASSERT_TRUE(std::regex_search(r.err, m, std::regex("rendered ([0-9]+) projects"))) << r.err;
    EXPECT_GE(std::stoul(m[1].str()), registeredModes().size()) << r.err;
    for (const ModeInfo* mode : registeredModes())
        EXPECT_NE(r.err.find(mode->name + " demo:"), std::string::npos) << "no demo of mode " << mode->name << " in:\n" << r.err;
}

}  // namespace tl

namespace tl {

TEST(Cli, OsmesaRenderMatchesTheCpuRender) {
    test::ScratchDir dir;
    writeClip(dir);
    ASSERT_TRUE(saveDocument(dir.file("mix.json"), "mix", {{"input", {{"path", "in_%03d.png"}}}, {"window", 3}, {"step", 3}}).ok());
    CliRun gpu = timelight("render " + q(dir.file("mix.json")) + " -o " + q(dir.file("gpu_%02d.exr")) + " --gpu osmesa --quiet");
    if (gpu.status != 0 && gpu.err.find("OSMesa") != std::string::npos) GTEST_SKIP() << "no OSMesa context: " << gpu.err;
    ASSERT_EQ(gpu.status, 0) << gpu.err;
    ASSERT_EQ(timelight("render " + q(dir.file("mix.json")) + " -o " + q(dir.file("cpu_%02d.exr")) + " --gpu none --quiet").status, 0);
    for (int i = 0; i < 8; ++i) {
        std::string n = (i < 10 ? "0" : "") + std::to_string(i) + ".exr";
        auto a = readImage(dir.file("gpu_" + n)), b = readImage(dir.file("cpu_" + n));
        ASSERT_TRUE(a.ok() && b.ok()) << n;
        EXPECT_IMAGES_NEAR(a->view(), b->view(), 1e-3f);
    }
}

}  // namespace tl
