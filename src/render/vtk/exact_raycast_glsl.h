#pragma once
// GLSL (version 150, inserted into VTK's raycasterfs.glsl) that integrates one ray exactly as
// CpuRaycaster does; see exact_raycast_glsl.cpp for the layout of the data it reads.
namespace hdrvr::vtkglsl {

// Declarations and functions, inserted after //VTK::DepthPeeling::Dec (so after VTK's own
// declarations of in_volume and the custom uniforms).
extern const char* const kDeclarations;
// Inserted after //VTK::Shading::Init: integrates the ray and stops VTK's own loop.
extern const char* const kCastRay;
// Inserted after //VTK::RenderToImage::Exit (the end of finalizeRayCast): the fragment's outputs,
// 0: the result, 1: (samples, skipped samples) of the ray.
extern const char* const kWriteResult;

// Rows of the table area (each `nodes` floats, see RenderTables): q, ∫q (hi, lo), a*, b*, q·a*,
// ∫q·a* (hi, lo), q·b*, ∫q·b* (hi, lo), context q over the gradient, the TF level (shading), the node
// positions x0 + i·dx (hi, lo).
enum TableRow : int {
    kRowQ = 0, kRowFHi, kRowFLo, kRowA, kRowB, kRowQa, kRowFaHi, kRowFaLo, kRowQb, kRowFbHi, kRowFbLo,
    kRowContext, kRowLevel, kRowXHi, kRowXLo, kRowCount
};

}  // namespace hdrvr::vtkglsl
