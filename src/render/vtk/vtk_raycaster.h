#pragma once
// VTK's ray casters behind the VolumeRenderer interface, as peers for `hdrvr bench render`:
// vtkFixedPointVolumeRayCastMapper (CPU) and vtkGPUVolumeRayCastMapper (OpenGL; llvmpipe here).
// The same model as the reference: DVR with white emission, opacity per mm α₁(x) = 1 − exp(−σ(x)·1 mm)
// (ScalarOpacityUnitDistance 1 mm, so VTK's opacity correction gives 1 − exp(−σΔs)), and MIP with the
// TF applied to the maximum. Luminance = L_black + L_A·R from the frame buffer read back as float —
// which VTK quantizes to 1/255 (toolchain.md §3), so its JND error includes 8-bit quantization.
// Header without VTK types; needs an X server (xvfb-run -a). Sum operators are not offered (VTK's
// ADDITIVE clamps at 1).
#include "render/volume_renderer.h"

#include <string>

namespace hdrvr {

class VtkRaycaster final : public VolumeRenderer {
public:
    enum class Mapper { FixedPointCpu, Gpu };
    explicit VtkRaycaster(Mapper mapper, int frames = 5) : mapper_(mapper), frames_(frames) {}
    std::string name() const override;
    // seconds: median of `frames` renders after the first (which is reported as first_frame_seconds).
    // Throws Error when there is no X display or the operator is a sum.
    RenderResult render(const DerivedFields& fields, const RenderTables& tables, const Camera& camera,
                        const RenderSettings& settings) override;
    double firstFrameSeconds() const { return first_; }

private:
    Mapper mapper_;
    int frames_;
    double first_ = 0;
};

// Whether an X display is available for VTK (DISPLAY is set).
bool vtkDisplayAvailable();

}  // namespace hdrvr
