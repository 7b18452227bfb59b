#include "render/vtk/float_readback_pass.h"

#include <vtkObjectFactory.h>
#include <vtkOpenGLFramebufferObject.h>
#include <vtkOpenGLRenderWindow.h>
#include <vtkOpenGLState.h>
#include <vtkRenderState.h>
#include <vtkRenderer.h>
#include <vtkTextureObject.h>
#include <vtk_glew.h>

namespace hdrvr {

vtkStandardNewMacro(FloatReadbackPass);

FloatReadbackPass::~FloatReadbackPass() {
    if (fbo_) fbo_->Delete();
    if (target_) target_->Delete();
    if (target1_) target1_->Delete();
    if (depth_) depth_->Delete();
}

void FloatReadbackPass::Render(const vtkRenderState* s) {
    this->NumberOfRenderedProps = 0;
    vtkRenderer* r = s->GetRenderer();
    auto* win = vtkOpenGLRenderWindow::SafeDownCast(r->GetRenderWindow());
    if (!win || !this->DelegatePass) return;
    int w = 0, h = 0, x0 = 0, y0 = 0;
    r->GetTiledSizeAndOrigin(&w, &h, &x0, &y0);
    if (!fbo_) {
        fbo_ = vtkOpenGLFramebufferObject::New();
        fbo_->SetContext(win);
    }
    if (!target_) {
        target_ = vtkTextureObject::New();
        target_->SetContext(win);
    }
    if (target_->GetWidth() != unsigned(w) || target_->GetHeight() != unsigned(h) || target_->GetHandle() == 0)
        target_->Allocate2D(unsigned(w), unsigned(h), 4, VTK_FLOAT);  // GL_RGBA32F
    if (!target1_) {
        target1_ = vtkTextureObject::New();
        target1_->SetContext(win);
    }
    if (target1_->GetWidth() != unsigned(w) || target1_->GetHeight() != unsigned(h) || target1_->GetHandle() == 0)
        target1_->Allocate2D(unsigned(w), unsigned(h), 4, VTK_FLOAT);
    win->GetState()->PushFramebufferBindings();
    // RenderDelegate's own depth renderbuffer does not match the depth format the volume mapper blits
    // into ("depth attachment format mismatch"), so the delegate is rendered here with a depth texture.
    if (!depth_) {
        depth_ = vtkTextureObject::New();
        depth_->SetContext(win);
    }
    if (depth_->GetWidth() != unsigned(w) || depth_->GetHeight() != unsigned(h) || depth_->GetHandle() == 0)
        depth_->AllocateDepth(unsigned(w), unsigned(h), vtkTextureObject::Native);
    vtkRenderState s2(r);
    s2.SetPropArrayAndCount(s->GetPropArray(), s->GetPropArrayCount());
    s2.SetFrameBuffer(fbo_);
    fbo_->Bind();
    fbo_->AddColorAttachment(0, target_);
    fbo_->AddColorAttachment(1, target1_);
    fbo_->ActivateDrawBuffers(2);
    fbo_->AddDepthAttachment(depth_);
    fbo_->StartNonOrtho(w, h);
    this->DelegatePass->Render(&s2);
    this->NumberOfRenderedProps = this->DelegatePass->GetNumberOfRenderedProps();
    fbo_->Bind(GL_READ_FRAMEBUFFER);
    fbo_->ActivateReadBuffer(0);
    pixels.assign(size_t(w) * size_t(h) * 4, 0.0f);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(0, 0, w, h, GL_RGBA, GL_FLOAT, pixels.data());
    fbo_->ActivateReadBuffer(1);
    pixels1.assign(size_t(w) * size_t(h) * 4, 0.0f);
    glReadPixels(0, 0, w, h, GL_RGBA, GL_FLOAT, pixels1.data());
    width = w;
    height = h;
    win->GetState()->PopFramebufferBindings();
}

void FloatReadbackPass::ReleaseGraphicsResources(vtkWindow* w) {
    this->Superclass::ReleaseGraphicsResources(w);
    if (fbo_) {
        fbo_->Delete();
        fbo_ = nullptr;
    }
    if (target_) {
        target_->Delete();
        target_ = nullptr;
    }
    if (target1_) {
        target1_->Delete();
        target1_ = nullptr;
    }
    if (depth_) {
        depth_->Delete();
        depth_ = nullptr;
    }
}

}  // namespace hdrvr
