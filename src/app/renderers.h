#pragma once
// The renderer registry of this build (render/renderer_registry.h) with every factory the build has:
// the CPU reference, and the VTK GPU path when hdrvr is built with VTK. The CLI and the viewer select
// renderers through it only.
#include "render/renderer_registry.h"

namespace hdrvr::app {

const RendererRegistry& renderers();

}  // namespace hdrvr::app
