#include "app/renderers.h"

#include "render/cpu/cpu_raycaster.h"
#ifdef HDRVR_HAVE_VTK
#include "render/vtk/vtk_renderer.h"
#endif

namespace hdrvr::app {

const RendererRegistry& renderers() {
    static const RendererRegistry registry = [] {
        RendererRegistry r;
        provideCpuRenderers(r);
#ifdef HDRVR_HAVE_VTK
        provideVtkRenderers(r);
#endif
        return r;
    }();
    return registry;
}

}  // namespace hdrvr::app
