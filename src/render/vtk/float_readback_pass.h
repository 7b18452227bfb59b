#pragma once
// A render pass that renders its delegate (vtkRenderStepsPass) into an RGBA32F texture and reads the
// floats back with glReadPixels(GL_FLOAT) (toolchain.md §3b): VTK's volume output without the 8-bit
// quantisation of the default framebuffer. A second RGBA32F target (colour attachment 1, the shader's
// gl_FragData[1]) is read back into `pixels1`. Internal to src/render/vtk (includes VTK).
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

    std::vector<float> pixels;   // RGBA, rows bottom-up as GL gives them
    std::vector<float> pixels1;  // the same of attachment 1
    int width = 0, height = 0;

protected:
    FloatReadbackPass() = default;
    ~FloatReadbackPass() override;

private:
    vtkOpenGLFramebufferObject* fbo_ = nullptr;
    vtkTextureObject* target_ = nullptr;
    vtkTextureObject* target1_ = nullptr;
    vtkTextureObject* depth_ = nullptr;
    FloatReadbackPass(const FloatReadbackPass&) = delete;
    void operator=(const FloatReadbackPass&) = delete;
};

}  // namespace hdrvr
