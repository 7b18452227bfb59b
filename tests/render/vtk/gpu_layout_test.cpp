// The GPU path's one layout definition (render/vtk/gpu_layout.h): the shader reads the texture and
// the uniforms by the names the tables give, never by numbers of its own. No X server needed.
#include "render/vtk/exact_raycast_glsl.h"
#include "render/vtk/gpu_layout.h"

#include <gtest/gtest.h>

#include <regex>
#include <set>
#include <string>

namespace hdrvr::vtkglsl {
namespace {

std::string shader() { return layoutGlsl() + kDeclarations + kCastRay + kWriteResult; }

TEST(GpuLayout, EveryUniformOfTheTableIsReadByTheShaderUnderItsName) {
    const std::string s = shader();
    std::set<std::string> names;
    for (const UniformInfo& u : kUniforms) {
        EXPECT_TRUE(names.insert(u.name).second) << u.name << " twice";
        EXPECT_TRUE(std::regex_search(s, std::regex(std::string("\\b") + u.name + "\\b"))) << u.name << " unused by the shader";
        EXPECT_FALSE(std::string(u.meaning).empty()) << u.name;
    }
    for (const BlockInfo& b : kBlocks) EXPECT_NE(s.find(b.define), std::string::npos) << b.define;
}

TEST(GpuLayout, TableRowsAreDefinedFromTheTableAndReadOnlyByThoseNames) {
    const std::string defines = layoutGlsl();
    for (const TableRowInfo& r : kTableRows)
        EXPECT_NE(defines.find("#define " + std::string(r.define) + " " + std::to_string(r.row) + "\n"), std::string::npos)
            << r.define;
    // No table read with a literal row number (hd_tab(13, …)): a row moved in the table would not move there.
    const std::string s = shader();
    std::smatch m;
    EXPECT_FALSE(std::regex_search(s, m, std::regex(R"(hd_(tab|at|mean)\(\s*[0-9])"))) << m.str();
}

}  // namespace
}  // namespace hdrvr::vtkglsl
