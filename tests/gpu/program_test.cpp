#include "gpu/program.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>

#include "gpu_fixture.h"
#include "support/test_support.h"

namespace tl::gpu {
namespace {

using test::GpuFixture;

// Points TL_SHADER_DIR at a scratch shader folder for one test.
class ScratchShaders {
public:
    ScratchShaders() {
        std::filesystem::create_directories(m_dir.path() / "common");
        ::setenv("TL_SHADER_DIR", m_dir.path().c_str(), 1);
    }
    ~ScratchShaders() { ::unsetenv("TL_SHADER_DIR"); }
    void write(const std::string& rel, const std::string& text) {
        std::ofstream(m_dir.path() / rel) << text;
    }

private:
    tl::test::ScratchDir m_dir;
};

TEST_F(GpuFixture, ShaderDirComesFromTheEnvironmentFirst) {
    ::unsetenv("TL_SHADER_DIR");
    EXPECT_EQ(shaderDir(), TL_SHADER_DIR);
    ::setenv("TL_SHADER_DIR", "/elsewhere", 1);
    EXPECT_EQ(shaderDir(), "/elsewhere");
    ::unsetenv("TL_SHADER_DIR");
}

TEST_F(GpuFixture, IncludesAreResolvedWithLineDirectivesAndDefinesFollowTheVersion) {
    auto src = loadShaderSource("core/weighted_sum.comp", {"TL_OUT_FORMAT rgba16f"});
    ASSERT_TRUE(src) << src.error().message;
    ASSERT_EQ(src->files.size(), 2u);
    EXPECT_EQ(src->files[0], "core/weighted_sum.comp");
    EXPECT_EQ(src->files[1], "common/grid.glsl");
    EXPECT_EQ(src->text.rfind("#version 430\n#define TL_OUT_FORMAT rgba16f\n#line 2 0\n", 0), 0u)
        << src->text.substr(0, 80);
    EXPECT_NE(src->text.find("#line 1 1\n"), std::string::npos);
    EXPECT_NE(src->text.find("bool insideImage("), std::string::npos);
    EXPECT_EQ(src->text.find("#include"), std::string::npos);
}

TEST_F(GpuFixture, ACompileErrorNamesTheFileAndCarriesTheCompilerLog) {
    ScratchShaders dir;
    dir.write("common/helper.glsl", "float helper(float x) { return x * 2.0; }\n");
    dir.write("broken.comp",
              "#version 430\n"
              "#include \"common/helper.glsl\"\n"
              "layout(local_size_x = 1) in;\n"
              "void main() {\n"
              "    float y = helper(undeclaredThing);\n"
              "}\n");
    auto p = ComputeProgram::load("broken.comp");
    ASSERT_FALSE(p);
    const std::string& m = p.error().message;
    EXPECT_EQ(p.error().kind, ErrorKind::Internal);
    EXPECT_NE(m.find("\"broken.comp\" does not compile"), std::string::npos) << m;
    EXPECT_NE(m.find("undeclaredThing"), std::string::npos) << m;  // the compiler's own words
    EXPECT_NE(m.find("broken.comp:5"), std::string::npos) << m;    // line 5 of the file, not of the source
}

TEST_F(GpuFixture, AnErrorInAnIncludedFileNamesThatFile) {
    ScratchShaders dir;
    dir.write("common/bad.glsl", "// a helper\nfloat bad() { return nonsense; }\n");
    dir.write("uses_bad.comp",
              "#version 430\n#include \"common/bad.glsl\"\nlayout(local_size_x = 1) in;\nvoid main() {}\n");
    auto p = ComputeProgram::load("uses_bad.comp");
    ASSERT_FALSE(p);
    EXPECT_NE(p.error().message.find("common/bad.glsl:2"), std::string::npos) << p.error().message;
}

TEST_F(GpuFixture, AMissingShaderOrIncludeIsAnErrorNamingIt) {
    ScratchShaders dir;
    dir.write("lonely.comp", "#version 430\n#include \"common/absent.glsl\"\nvoid main() {}\n");
    auto missing = ComputeProgram::load("nowhere.comp");
    ASSERT_FALSE(missing);
    EXPECT_NE(missing.error().message.find("nowhere.comp"), std::string::npos) << missing.error().message;
    EXPECT_NE(missing.error().message.find("TL_SHADER_DIR"), std::string::npos) << missing.error().message;
    auto include = ComputeProgram::load("lonely.comp");
    ASSERT_FALSE(include);
    EXPECT_NE(include.error().message.find("common/absent.glsl"), std::string::npos) << include.error().message;
}

TEST(GroupCount, RoundsUp) {
    EXPECT_EQ(groupCount(97, 16), 7);
    EXPECT_EQ(groupCount(96, 16), 6);
    EXPECT_EQ(groupCount(1, 16), 1);
    EXPECT_EQ(groupCount(0, 16), 0);
}

}  // namespace
}  // namespace tl::gpu
