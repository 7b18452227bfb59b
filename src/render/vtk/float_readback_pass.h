#pragma once
// A render pass that renders its delegate (vtkRenderStepsPass) into an RGBA32F texture and reads the
// floats back with glReadPixels(GL_FLOAT) (toolchain.md §3b): VTK's volume output without the 8-bit
// quantisation of the default framebuffer. Internal to src/render/vtk (includes VTK).
#include <vtkImageProcessingPass.h>

#include <vector>

class vtkOpenGLFramebufferObject;
class vtkTextureObject;

namespace hdrvr {

class FloatReadbackPass : public vtkImageProcessingPass {
public:
    static FloatReadbackPass* New();
    vtkTypeMacro(FloatReadbackPass, vtkImageProcessingPass)

    void Render(const vtkRenderState* s) override;
    void ReleaseGraphicsResources(vtkWindow* w) override;

    std::vector<float> pixels;  // RGBA, rows bottom-up as GL gives them
    int width = 0, height = 0;

protected:
    FloatReadbackPass() = default;
    ~FloatReadbackPass() override;

private:
    vtkOpenGLFramebufferObject* fbo_ = nullptr;
    vtkTextureObject* target_ = nullptr;
    vtkTextureObject* depth_ = nullptr;
    FloatReadbackPass(const FloatReadbackPass&) = delete;
    void operator=(const FloatReadbackPass&) = delete;
};

}  // namespace hdrvr
