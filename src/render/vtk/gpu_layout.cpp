#include "render/vtk/gpu_layout.h"

namespace hdrvr::vtkglsl {

std::string layoutGlsl() {
    std::string s;
    for (const TableRowInfo& r : kTableRows) s += "#define " + std::string(r.define) + " " + std::to_string(r.row) + "\n";
    s += "#define " + std::string(kBlocks[0].define) + " 0\n";
    return s;
}

}  // namespace hdrvr::vtkglsl
