#pragma once
// The VTK GPU path's texture layout and uniforms, defined once: pack() (gpu_scene.cpp) fills the
// texture by these tables, GpuScene::setView binds the uniforms by them, and the shader
// (exact_raycast_glsl.cpp) reads the texture through the #defines layoutGlsl() emits from them.
//
// One R32F 3D texture, VTK's in_volume[0], channel r, read with texelFetch (hd_sample may take one
// filtered fetch instead, HD_HW_TRILINEAR), so no filtering or normalisation by the GPU changes a value:
//  - field blocks (kBlocks, stacked in that order from slice 0, those a render needs): each
//    (nx + 2)·(ny + 2)·(nz + 2) texels, voxel (i, j, k) at texel (i + 1, j + 1, z + k + 1) with z the
//    block's first slice; the one-texel shell is a copy of the border (it only enlarges the box VTK
//    rasterises, so that every pixel whose ray meets the voxel box [−0.5, n − 0.5] gets a fragment);
//  - from slice hd_zT the table area, filled linearly and addressed by hd_lin (L → x = L mod 2^sx,
//    y = (L >> sx) mod 2^sy, z = zT + (L >> (sx + sy))): the rows of kTableRows (hd_N floats each, row r
//    node i at r·hd_N + i), then from hd_cellBase one float per macro cell (max operators the cell's
//    maximum, DVR/sum 1 where nothing is integrated), then from hd_shadeBase the shading table
//    (ShadeTable, render/shade_table.h: hd_shadeNl levels × 33 Phong factors).
#include <array>
#include <cstddef>
#include <string>

namespace hdrvr::vtkglsl {

// The uniforms the shader reads (VTK declares them from the custom uniforms set per render).
enum class Uniform : int {
    C, D, Spacing, F, R, U, Dims, Size, TanHalf, Persp, Mirror,                    // camera
    N, ShiftX, ShiftXY, MaskX, MaskY, ZG, ZM, ZT, ZV, CellBase, ShadeBase, ShadeNl,  // layout
    TexDims, Cells, Block,                                                         // texture, macro cells
    Ambient, Diffuse, Specular, Shininess,                                         // shading
    H, Eps, X0, Dx, GX0, GDx,                                                      // march, tables
    CutCount, CutPlanes,                                                           // cuts
    Count
};
struct UniformInfo {
    Uniform uniform;
    const char* name;     // in the GLSL
    const char* meaning;  // with its unit
};
inline constexpr std::array<UniformInfo, static_cast<std::size_t>(Uniform::Count)> kUniforms{{
    {Uniform::C, "hd_C", "the volume's centre, voxel coordinates (rays are relative to it)"},
    {Uniform::D, "hd_D", "eye to centre, mm"},
    {Uniform::Spacing, "hd_spacing", "voxel spacing, mm"},
    {Uniform::F, "hd_F", "view direction, voxels per mm"},
    {Uniform::R, "hd_R", "image right at u = 1, voxels"},
    {Uniform::U, "hd_U", "image up at v = 1, voxels"},
    {Uniform::Dims, "hd_dims", "the field's voxels per axis"},
    {Uniform::Size, "hd_size", "image size, pixels"},
    {Uniform::TanHalf, "hd_t", "perspective: tan of half the vertical field of view"},
    {Uniform::Persp, "hd_persp", "1: perspective, 0: orthographic"},
    {Uniform::Mirror, "hd_mirror", "1: a left-handed volume (the image is mirrored back on read-back)"},
    {Uniform::N, "hd_N", "nodes per table row"},
    {Uniform::ShiftX, "hd_shiftX", "table area: log2 of its texels per row"},
    {Uniform::ShiftXY, "hd_shiftXY", "table area: log2 of its texels per slice"},
    {Uniform::MaskX, "hd_maskX", "table area: 2^shiftX − 1"},
    {Uniform::MaskY, "hd_maskY", "table area: 2^shiftY − 1"},
    {Uniform::ZG, "hd_zG", "first slice of the gradient block (focus+context; 0 when absent)"},
    {Uniform::ZM, "hd_zM", "first slice of the padding mask block (0 when absent)"},
    {Uniform::ZT, "hd_zT", "first slice of the table area"},
    {Uniform::ZV, "hd_zV", "first slice of the value block (shading of another operand; 0 when absent)"},
    {Uniform::CellBase, "hd_cellBase", "table area: linear index of macro cell 0"},
    {Uniform::ShadeBase, "hd_shadeBase", "table area: linear index of the shading table"},
    {Uniform::ShadeNl, "hd_shadeNl", "shading table: levels"},
    {Uniform::TexDims, "hd_texDims", "texture size, texels"},
    {Uniform::Cells, "hd_cells", "macro cells per axis"},
    {Uniform::Block, "hd_block", "macro cell side, voxels"},
    {Uniform::Ambient, "hd_ambient", "Phong ambient weight"},
    {Uniform::Diffuse, "hd_diffuse", "Phong diffuse weight"},
    {Uniform::Specular, "hd_specular", "Phong specular weight"},
    {Uniform::Shininess, "hd_shininess", "Phong exponent"},
    {Uniform::H, "hd_h", "step, mm"},
    {Uniform::Eps, "hd_eps", "DVR early termination: transmittance"},
    {Uniform::X0, "hd_x0", "first node of the quantity's table, operand units"},
    {Uniform::Dx, "hd_dx", "node spacing of the quantity's table, operand units"},
    {Uniform::GX0, "hd_gx0", "first node of the context table, gradient units"},
    {Uniform::GDx, "hd_gdx", "node spacing of the context table, gradient units"},
    {Uniform::CutCount, "hd_nCuts", "cut half-spaces in use (render/cuts.h)"},
    {Uniform::CutPlanes, "hd_cuts", "cut half-spaces m·q >= w, q in voxels relative to hd_C (|m| = 1; kMaxCutHalfSpaces rows)"},
}};
constexpr const char* uniformName(Uniform u) { return kUniforms[static_cast<std::size_t>(u)].name; }

// The field blocks, in the order they are stacked.
enum class Block : int { Operand, Gradient, Padding, Value, Count };
struct BlockInfo {
    Block block;
    Uniform first;        // the uniform holding its first slice (the operand's is always 0)
    const char* define;   // GLSL name of its first slice
    const char* meaning;
};
inline constexpr std::array<BlockInfo, static_cast<std::size_t>(Block::Count)> kBlocks{{
    {Block::Operand, Uniform::Count, "HD_Z_OPERAND", "the operand field (every render; slice 0)"},
    {Block::Gradient, Uniform::ZG, "hd_zG", "gradient magnitude (focus+context)"},
    {Block::Padding, Uniform::ZM, "hd_zM", "padding mask, 1 = padding (volumes with padding)"},
    {Block::Value, Uniform::ZV, "hd_zV", "the value field (shading with another operand: its normals)"},
}};

// Rows of the table area (each hd_N floats, the nodes of RenderTables).
enum TableRow : int {
    kRowQ = 0, kRowFHi, kRowFLo, kRowA, kRowB, kRowQa, kRowFaHi, kRowFaLo, kRowQb, kRowFbHi, kRowFbLo,
    kRowContext, kRowLevel, kRowXHi, kRowXLo, kRowCount
};
struct TableRowInfo {
    TableRow row;
    const char* define;  // GLSL name of its index
    const char* meaning;
};
inline constexpr std::array<TableRowInfo, kRowCount> kTableRows{{
    {kRowQ, "HD_ROW_Q", "q: the bound quantity (σ in 1/mm for DVR, L − L_black for sum, L for max)"},
    {kRowFHi, "HD_ROW_F_HI", "∫q from the first node (high float)"},
    {kRowFLo, "HD_ROW_F_LO", "∫q (low float: the rest of the double)"},
    {kRowA, "HD_ROW_A", "a* (chroma)"},
    {kRowB, "HD_ROW_B", "b* (chroma)"},
    {kRowQa, "HD_ROW_QA", "q·a*"},
    {kRowFaHi, "HD_ROW_FA_HI", "∫q·a* (high float)"},
    {kRowFaLo, "HD_ROW_FA_LO", "∫q·a* (low float)"},
    {kRowQb, "HD_ROW_QB", "q·b*"},
    {kRowFbHi, "HD_ROW_FB_HI", "∫q·b* (high float)"},
    {kRowFbLo, "HD_ROW_FB_LO", "∫q·b* (low float)"},
    {kRowContext, "HD_ROW_CONTEXT", "context q over the gradient magnitude (focus+context)"},
    {kRowLevel, "HD_ROW_LEVEL", "the TF level, JND (shading)"},
    {kRowXHi, "HD_ROW_X_HI", "node position x0 + i·dx (high float)"},
    {kRowXLo, "HD_ROW_X_LO", "node position (low float)"},
}};

// hd_mean reads an integrand's row and its antiderivative's (high, low) in the next two rows.
static_assert(kRowFHi == kRowQ + 1 && kRowFLo == kRowQ + 2 && kRowFaHi == kRowQa + 1 && kRowFaLo == kRowQa + 2 &&
                  kRowFbHi == kRowQb + 1 && kRowFbLo == kRowQb + 2,
              "an integrand row is followed by its antiderivative's high and low rows");

constexpr bool layoutTablesInEnumOrder() {
    for (std::size_t i = 0; i < kUniforms.size(); ++i)
        if (static_cast<std::size_t>(kUniforms[i].uniform) != i) return false;
    for (std::size_t i = 0; i < kBlocks.size(); ++i)
        if (static_cast<std::size_t>(kBlocks[i].block) != i) return false;
    for (std::size_t i = 0; i < kTableRows.size(); ++i)
        if (static_cast<std::size_t>(kTableRows[i].row) != i) return false;
    return true;
}
static_assert(layoutTablesInEnumOrder(), "gpu_layout.h: one row per enum value, in the enum's order");

// "#define HD_ROW_Q 0" … and "#define HD_Z_OPERAND 0": the layout's constants for the shader.
std::string layoutGlsl();

}  // namespace hdrvr::vtkglsl
