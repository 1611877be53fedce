// What the command line promises on bad input and hostile conditions (docs/architecture.md, "What
// timelight promises"): one `timelight:` line and exit 1 (2 for usage), never a crash, a hang or a
// changed input; outputs appear whole or not at all, with no temporaries left behind.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

#include "cli/cli_support.h"
#include "core/cache/disk_cache.h"
#include "core/document/document.h"
#include "core/document/mode_registry.h"
#include "support/test_support.h"

extern char** environ;

namespace tl {

namespace {

namespace fs = std::filesystem;

/// Every file under dir (hidden ones too) and its bytes, to prove a failed command changed nothing.
std::map<std::string, std::string> snapshot(const fs::path& dir) {
    std::map<std::string, std::string> out;
    std::error_code ec;
    for (fs::recursive_directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
        std::error_code e;
        if (it->is_symlink(e)) {
            out[it->path().lexically_relative(dir).string()] = "-> " + fs::read_symlink(it->path(), e).string();
            it.disable_recursion_pending();
            continue;
        }
        if (!it->is_regular_file(e)) continue;
        std::ifstream in(it->path(), std::ios::binary);
        std::stringstream ss;
        ss << in.rdbuf();
        out[it->path().lexically_relative(dir).string()] = ss.str();
    }
    return out;
}

/// The names under dir that look like a temporary (".NAME.tmp-PID..." files or cache folders).
std::vector<std::string> temporaries(const fs::path& dir) {
    std::vector<std::string> out;
    std::error_code ec;
    for (fs::recursive_directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec))
        if (it->path().filename().string().find(".tmp-") != std::string::npos) out.push_back(it->path().string());
    return out;
}

/// Exactly one line, the `timelight:` error line, containing every one of `parts`.
::testing::AssertionResult oneErrorLine(const CliRun& r, std::initializer_list<std::string> parts) {
    if (std::count(r.err.begin(), r.err.end(), '\n') != 1 || r.err.rfind("timelight: ", 0) != 0)
        return ::testing::AssertionFailure() << "not one `timelight:` line:\n" << r.err;
    for (const std::string& p : parts)
        if (r.err.find(p) == std::string::npos) return ::testing::AssertionFailure() << "no \"" << p << "\" in: " << r.err;
    return ::testing::AssertionSuccess();
}

void writeText(const std::string& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

const char* kMix = R"({"timelight": 1, "mode": "mix", "input": {"path": "in_%03d.png"}, "window": 4, "step": 4)";

}  // namespace

TEST(CliReliability, ANumberBeyondADoubleIsRefusedWithItsPointer) {
    test::ScratchDir dir;
    writeClip(dir);
    writeText(dir.file("p.json"), std::string(kMix) + R"(, "fps": 1e309})");
    writeText(dir.file("w.json"), std::string(kMix) + R"(, "weights": [1, 2, -1e400]})");
    const auto before = snapshot(dir.path());
    CliRun fps = timelight("render " + q(dir.file("p.json")) + " -o " + q(dir.file("x.png")));
    EXPECT_EQ(fps.status, 1);
    EXPECT_TRUE(oneErrorLine(fps, {"p.json", "/fps", "1e309"}));
    CliRun weights = timelight("render " + q(dir.file("w.json")) + " -o " + q(dir.file("x.png")));
    EXPECT_EQ(weights.status, 1);
    EXPECT_TRUE(oneErrorLine(weights, {"/weights/2", "-1e400"}));
    EXPECT_EQ(snapshot(dir.path()), before);
}

TEST(CliReliability, DeepNestingIsRefusedAndQuotedValuesStayShort) {
    test::ScratchDir dir;
    writeClip(dir);
    const std::string deep = std::string(100000, '[') + std::string(100000, ']');
    writeText(dir.file("deep.json"), std::string(kMix) + R"(, "fps": )" + deep + "}");
    CliRun r = timelight("render " + q(dir.file("deep.json")) + " -o " + q(dir.file("x.png")));
    EXPECT_EQ(r.status, 1);
    EXPECT_TRUE(oneErrorLine(r, {"deep.json", "/fps", "deeper than"}));
    // Nesting within the limit, in a field whose error message quotes the value: the quote is cut.
    const std::string nested = std::string(200, '[') + std::string(200, ']');
    writeText(dir.file("quoted.json"),
              R"({"timelight": 1, "mode": "mix", "input": {"path": "in_%03d.png", "color_space": )" + nested + "}}");
    CliRun quoted = timelight("render " + q(dir.file("quoted.json")) + " -o " + q(dir.file("x.png")));
    EXPECT_EQ(quoted.status, 1);
    EXPECT_TRUE(oneErrorLine(quoted, {"/input/color_space", "[[[...]]]"}));
    EXPECT_LT(quoted.err.size(), 300u) << quoted.err;
    EXPECT_FALSE(fs::exists(dir.file("x.png")));
}

TEST(CliReliability, ADuplicateKeyIsRefusedWithItsPointer) {
    test::ScratchDir dir;
    writeClip(dir);
    writeText(dir.file("p.json"), R"({"timelight": 1, "mode": "mix", "input": {"path": "in_%03d.png", "path": "other_%03d.png"}})");
    CliRun r = timelight("render " + q(dir.file("p.json")) + " -o " + q(dir.file("x.png")));
    EXPECT_EQ(r.status, 1);
    EXPECT_TRUE(oneErrorLine(r, {"p.json", "/input/path", "twice"}));
    writeText(dir.file("top.json"), R"({"timelight": 1, "mode": "mix", "window": 2, "input": {"path": "in_%03d.png"}, "window": 3})");
    CliRun top = timelight("render " + q(dir.file("top.json")) + " -o " + q(dir.file("x.png")));
    EXPECT_EQ(top.status, 1);
    EXPECT_TRUE(oneErrorLine(top, {"/window", "twice"}));
}

TEST(CliReliability, SymbolicLinkLoopsAreNamedNotCrashedOn) {
    test::ScratchDir dir;
    writeClip(dir);
    fs::create_symlink("loop.png", dir.path() / "loop.png");
    fs::create_symlink("loop.json", dir.path() / "loop.json");
    writeText(dir.file("p.json"), R"({"timelight": 1, "mode": "mix", "input": {"path": "loop.png"}})");
    CliRun media = timelight("render " + q(dir.file("p.json")) + " -o " + q(dir.file("x.png")));
    EXPECT_EQ(media.status, 1);
    EXPECT_TRUE(oneErrorLine(media, {"loop.png", "loop"}));
    CliRun project = timelight("render " + q(dir.file("loop.json")) + " -o " + q(dir.file("x.png")));
    EXPECT_EQ(project.status, 1);
    EXPECT_TRUE(oneErrorLine(project, {"loop.json", "loop"}));
    EXPECT_EQ(project.err.find("no such file"), std::string::npos) << project.err;
    // A loop among a sequence's frames is not a frame.
    fs::create_symlink("in_024.png", dir.path() / "in_024.png");
    writeText(dir.file("seq.json"), std::string(kMix) + "}");
    CliRun seq = timelight("render " + q(dir.file("seq.json")) + " -o " + q(dir.file("out_%02d.png")) + " --quiet");
    EXPECT_EQ(seq.status, 0) << seq.err;
}

TEST(CliReliability, DevicesAndPipesAreRefusedNotReadForever) {
    test::ScratchDir dir;
    fs::create_symlink("/dev/zero", dir.path() / "zero.png");
    fs::create_symlink("/dev/zero", dir.path() / "zero.mp4");
    ASSERT_EQ(::mkfifo(dir.file("fifo.json").c_str(), 0600), 0);
    writeText(dir.file("photo.json"), R"({"timelight": 1, "mode": "mix", "input": {"path": "zero.png"}})");
    writeText(dir.file("movie.json"), R"({"timelight": 1, "mode": "mix", "input": {"path": "zero.mp4"}})");
    // `timeout` turns a hang into a failure of this test instead of a stuck suite.
    const auto start = std::chrono::steady_clock::now();
    for (const std::string& project : {std::string("/dev/zero"), dir.file("fifo.json")}) {
        CliRun r = timelight("render " + q(project) + " -o " + q(dir.file("x.png")), false, "");
        EXPECT_EQ(r.status, 1) << project;
        EXPECT_TRUE(oneErrorLine(r, {project, "not a regular file"}));
    }
    for (const char* project : {"photo.json", "movie.json"}) {
        CliRun r = timelight("render " + q(dir.file(project)) + " -o " + q(dir.file("x.png")));
        EXPECT_EQ(r.status, 1) << project;
        EXPECT_TRUE(oneErrorLine(r, {"zero.", "not a regular file"}));
    }
    EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(30));
    EXPECT_FALSE(fs::exists(dir.file("x.png")));
}

TEST(CliReliability, AnOutputNamingAnInputIsRefusedAndTheInputKept) {
    test::ScratchDir dir;
    writeClip(dir);
    writeText(dir.file("p.json"), std::string(kMix) + "}");
    fs::create_directories(dir.path() / "sub");
    fs::create_symlink(dir.path(), dir.path() / "sub" / "link");
    const auto before = snapshot(dir.path());
    struct Case {
        std::string output, named;
    };
    for (const Case& c : {Case{"in_005.png", "in_005.png"}, Case{"in_%03d.png", "in_0"},
                          Case{"sub/../in_012.png", "in_012.png"}, Case{"sub/link/in_%03d.png", "in_0"}}) {
        CliRun r = timelight("render " + q(dir.file("p.json")) + " -o " + q(dir.file(c.output)) + " --quiet");
        EXPECT_EQ(r.status, 1) << c.output;
        EXPECT_TRUE(oneErrorLine(r, {c.named, "would overwrite", "/input/path"})) << c.output;
    }
    EXPECT_EQ(snapshot(dir.path()), before);
    EXPECT_TRUE(temporaries(dir.path()).empty());
}

#ifdef TL_ENOSPC_SHIM
TEST(CliReliability, AFullDiskFailsTheRenderAndLeavesNothing) {
    test::ScratchDir dir;
    writeClip(dir);
    writeText(dir.file("p.json"), std::string(kMix) + "}");
    fs::create_directories(dir.path() / "out");
    writeText(dir.file("out/old.png"), "an older render, kept");
    const auto before = snapshot(dir.path());
    // Every write to a temporary fails with ENOSPC (after 100 bytes: a short write first).
    const std::string env = std::string("LD_PRELOAD=") + TL_ENOSPC_SHIM + " TL_ENOSPC_MATCH=.tmp- TL_ENOSPC_AFTER=100";
    for (const std::string& out : {"still.png", "still.jpg", "still.exr", "old.png", "f_%02d.png", "clip.mp4", "clip.mkv"}) {
        CliRun r = timelight("render " + q(dir.file("p.json")) + " -o " + q(dir.file("out/" + out)) + " --quiet", false, env);
        EXPECT_EQ(r.status, 1) << out << ": " << r.err;
        EXPECT_TRUE(oneErrorLine(r, {"No space left on device"})) << out;
        EXPECT_EQ(snapshot(dir.path()), before) << out;
        EXPECT_TRUE(temporaries(dir.path()).empty()) << out;
    }
    // The shim is what failed them: without it the same render succeeds.
    CliRun ok = timelight("render " + q(dir.file("p.json")) + " -o " + q(dir.file("out/still.jpg")) + " --quiet");
    EXPECT_EQ(ok.status, 0) << ok.err;
}

/// Runs timelight with `args`, its writes to temporaries slowed by the shim (so it is caught in
/// the middle whatever the machine's speed), sends SIGTERM once a temporary appears under `watch`,
/// and returns the exit status (-1: ended by a signal) and stderr.
CliRun terminateMidway(const std::vector<std::string>& args, const fs::path& watch, const fs::path& stderrFile) {
    CliRun r;
    std::vector<std::string> all = {TL_EXE};
    all.insert(all.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& a : all) argv.push_back(a.data());
    argv.push_back(nullptr);
    std::vector<std::string> envStrings = {std::string("LD_PRELOAD=") + TL_ENOSPC_SHIM, "TL_SLOW_WRITE_MATCH=.tmp-",
                                           "TL_SLOW_WRITE_MS=200"};
    for (char** e = environ; *e; ++e)
        if (std::string(*e).rfind("LD_PRELOAD=", 0) != 0) envStrings.push_back(*e);
    std::vector<char*> envp;
    for (auto& e : envStrings) envp.push_back(e.data());
    envp.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 2, stderrFile.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    pid_t pid = 0;
    const int spawned = posix_spawn(&pid, TL_EXE, &actions, nullptr, argv.data(), envp.data());
    posix_spawn_file_actions_destroy(&actions);
    if (spawned != 0) return r;
    bool started = false;
    for (int i = 0; i < 600 && !started; ++i) {
        started = !temporaries(watch).empty();
        if (!started) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    EXPECT_TRUE(started) << "no temporary appeared";
    ::kill(pid, SIGTERM);
    int status = 0;
    if (::waitpid(pid, &status, 0) != pid) return r;
    r.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    std::ifstream err(stderrFile);
    std::stringstream ss;
    ss << err.rdbuf();
    r.err = ss.str();
    return r;
}

TEST(CliReliability, SigtermStopsARenderLikeCtrlCAndRemovesItsTemporaries) {
    test::ScratchDir dir;
    writeClip(dir);
    writeText(dir.file("p.json"), R"({"timelight": 1, "mode": "mix", "input": {"path": "in_%03d.png"}, "window": 1, "step": 1})");
    fs::create_directories(dir.path() / "out");
    CliRun r = terminateMidway({"render", dir.file("p.json"), "-o", dir.file("out/clip.mkv"), "--quiet"}, dir.path() / "out",
                               dir.path() / "stderr.txt");
    EXPECT_EQ(r.status, 143) << r.err;
    EXPECT_NE(r.err.find("interrupted"), std::string::npos) << r.err;
    EXPECT_TRUE(temporaries(dir.path()).empty());
    EXPECT_TRUE(test::listFiles(dir.path() / "out").empty());
}

TEST(CliReliability, SigtermDuringPreparationLeavesNoTemporaryCacheFolder) {
    test::ScratchDir dir;
    const ModeInfo* retime = findMode("retime");
    ASSERT_TRUE(retime && retime->makeDemo);
    SilentProgress progress;
    auto projects = retime->makeDemo(dir.path(), progress);
    ASSERT_TRUE(projects.ok()) << projects.error().message;
    const std::string project = projects->at(0).project;
    const fs::path cache = projectCacheFolder(project);
    CliRun r = terminateMidway({"retime", "segment", project, "--quiet"}, cache, dir.path() / "stderr.txt");
    EXPECT_EQ(r.status, 143) << r.err;
    EXPECT_NE(r.err.find("interrupted"), std::string::npos) << r.err;
    EXPECT_TRUE(temporaries(dir.path()).empty());
    // Nothing half-made was committed: the masks are still missing.
    auto doc = loadDocument(project);
    ASSERT_TRUE(doc.ok());
    RenderOptions farm;
    farm.noPrepare = true;
    farm.quiet = true;
    Status s = retime->render(RenderJob{*doc, dir.file("x.png"), farm}, progress);
    EXPECT_FALSE(s.ok());
}
#endif

TEST(CliReliability, CoordinatesFarOutsideThePhotoAreRefusedBeforeRendering) {
    test::ScratchDir dir;
    Image photo(96, 54, 3, PixelType::U8);
    for (int y = 0; y < 54; ++y)
        for (int x = 0; x < 96; ++x)
            for (int c = 0; c < 3; ++c) photo.at<std::uint8_t>(x, y, c) = static_cast<std::uint8_t>((x > 30 && x < 60 && y > 15 && y < 40) ? 220 : 30 + c * 20);
    ASSERT_TRUE(writeImage(dir.file("photo.png"), photo).ok());
    auto project = [&](const std::string& name, const std::string& lastPoint) {
        writeText(dir.file(name), R"({"timelight": 1, "mode": "motionblur", "photo": {"path": "photo.png"},
            "rect": [28, 12, 62, 42], "objects": [{"id": "a", "motion": {"type": "path", "path": [[45, 27], )" +
                                      lastPoint + "]}}]}");
    };
    project("far.json", "[50, 468118]");
    project("near.json", "[50, 40]");
    const auto start = std::chrono::steady_clock::now();
    CliRun far = timelight("render " + q(dir.file("far.json")) + " -o " + q(dir.file("far.png")) + " --quiet");
    EXPECT_EQ(far.status, 1);
    EXPECT_TRUE(oneErrorLine(far, {"far.json", "/objects/0/motion/path/1 ", "468118", "96x54"}));
    EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(30));
    EXPECT_FALSE(fs::exists(dir.file("far.png")));
    // The same project with the point in the photo renders: the check is against the photo.
    CliRun near = timelight("render " + q(dir.file("near.json")) + " -o " + q(dir.file("near.png")) + " --quiet");
    EXPECT_EQ(near.status, 0) << near.err;
    EXPECT_TRUE(fs::exists(dir.file("near.png")));
}

TEST(CliReliability, InBetweenFramesAreBounded) {
    test::ScratchDir dir;
    writeClip(dir);
    auto project = [&](const std::string& name, const std::string& source) {
        writeText(dir.file(name), R"({"timelight": 1, "mode": "shutter", "input": {"path": "in_%03d.png"}, "source": )" + source + "}");
    };
    project("many.json", R"({"fully_exposed": false, "in_between": 64})");
    project("angle.json", R"({"fully_exposed": false, "shutter_angle": 10})");
    CliRun many = timelight("render " + q(dir.file("many.json")) + " -o " + q(dir.file("x.png")) + " --quiet");
    EXPECT_EQ(many.status, 1);
    EXPECT_TRUE(oneErrorLine(many, {"/source/in_between ", "64", "0 to 15"}));
    // The default from a short source shutter is bounded too, and the message says what to set.
    CliRun angle = timelight("render " + q(dir.file("angle.json")) + " -o " + q(dir.file("x.png")) + " --quiet");
    EXPECT_EQ(angle.status, 1);
    EXPECT_TRUE(oneErrorLine(angle, {"/source/shutter_angle ", "35 in-between", "in_between"}));
    EXPECT_FALSE(fs::exists(dir.path() / "many.cache"));
    EXPECT_FALSE(fs::exists(dir.file("x.png")));
}

TEST(CliReliability, APatternPaddedBeyondNineDigitsIsAUsageError) {
    test::ScratchDir dir;
    writeClip(dir);
    writeText(dir.file("p.json"), std::string(kMix) + "}");
    CliRun r = timelight("render " + q(dir.file("p.json")) + " -o " + q(dir.file("w_%010d.png")) + " --quiet");
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_TRUE(oneErrorLine(r, {"w_%010d.png", "9 digits"}));
    EXPECT_FALSE(fs::exists(dir.file("w_%010d.png")));
    // A width beyond an int (found by the sequence_pattern fuzz target) is the same usage error.
    CliRun wide = timelight("render " + q(dir.file("p.json")) + " -o " + q(dir.file("w_%08888888882d.png")) + " --quiet");
    EXPECT_EQ(wide.status, 2) << wide.err;
    EXPECT_TRUE(oneErrorLine(wide, {"w_%08888888882d.png", "9 digits"}));
}

TEST(CliReliability, ASequenceIntoAMissingFolderCreatesIt) {
    test::ScratchDir dir;
    writeClip(dir);
    writeText(dir.file("p.json"), std::string(kMix) + "}");
    CliRun seq = timelight("render " + q(dir.file("p.json")) + " -o " + q(dir.file("new/deeper/f_%02d.png")) + " --quiet");
    EXPECT_EQ(seq.status, 0) << seq.err;
    EXPECT_EQ(test::listFiles(dir.path() / "new" / "deeper").size(), 6u);  // 24 frames, window 4, step 4
    // A still into a missing folder stays an error (more likely a typo).
    CliRun still = timelight("render " + q(dir.file("p.json")) + " -o " + q(dir.file("nope/x.png")) + " --quiet");
    EXPECT_EQ(still.status, 1);
    EXPECT_TRUE(oneErrorLine(still, {"does not exist"}));
    EXPECT_FALSE(fs::exists(dir.file("nope")));
}

}  // namespace tl
