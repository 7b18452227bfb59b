#pragma once
// GLSL (version 150, inserted into VTK's raycasterfs.glsl) that integrates one ray exactly as
// CpuRaycaster does. The layout of the data it reads and its uniforms: gpu_layout.h, whose
// layoutGlsl() must precede kDeclarations.
#include "render/vtk/gpu_layout.h"

namespace hdrvr::vtkglsl {

// Declarations and functions, inserted after //VTK::DepthPeeling::Dec (so after VTK's own
// declarations of in_volume and the custom uniforms).
extern const char* const kDeclarations;
// Inserted after //VTK::Shading::Init: integrates the ray and stops VTK's own loop.
extern const char* const kCastRay;
// Inserted after //VTK::RenderToImage::Exit (the end of finalizeRayCast): the fragment's outputs,
// 0: the result, 1: (samples, skipped samples) of the ray.
extern const char* const kWriteResult;

}  // namespace hdrvr::vtkglsl
