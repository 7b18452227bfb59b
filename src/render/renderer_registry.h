#pragma once
// The renderers hdrvr has, under one set of names used by `hdrvr render --renderer`, `hdrvr bench
// render`, the viewer's renderer box and `hdrvr-viewer --renderer`, and written into report.json
// (VolumeRenderer::name()).
//
// The names say which implementation renders, not only where: "cpu-raycaster" (the reference) and
// "vtk-gpu" (the VTK GPU path). They are the names report.json, the benchmarks' JSON and the viewer's
// stored preferences have always carried; the CLI's older "cpu" and "gpu" stay accepted as aliases.
//
// The rows live here; the factories are provided by the layer that owns each renderer (the CPU
// renderer by src/render/cpu, the VTK path by src/render/vtk), so this layer includes neither. A row
// without a factory is a renderer this build lacks (hdrvr built without VTK).
#include "render/volume_renderer.h"

#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace hdrvr {

inline constexpr const char* kCpuRaycasterName = "cpu-raycaster";
inline constexpr const char* kVtkGpuName = "vtk-gpu";

struct RendererEntry {
    std::string name;                  // canonical: VolumeRenderer::name() of what make() returns
    std::vector<std::string> aliases;  // older spellings that still select it
    std::string description;           // one line for help texts and tooltips
    std::string missing;               // why a build may lack it (empty: every build has it)
    bool needs_display = false;        // needs an X server (Xvfb works)
    std::function<std::unique_ptr<VolumeRenderer>()> make;  // empty: not in this build
    bool available() const { return static_cast<bool>(make); }
};

class RendererRegistry {
public:
    // Every renderer's row, none with a factory yet.
    RendererRegistry();
    // Attaches the factory of the renderer named `name`; Error when there is no such row.
    void provide(std::string_view name, std::function<std::unique_ptr<VolumeRenderer>()> make);
    const std::vector<RendererEntry>& entries() const { return entries_; }
    // The canonical names of the renderers this build has, in the table's order (the reference first).
    std::vector<std::string> availableNames() const;
    // Every name and alias of every row, available or not (what a command line may spell).
    std::vector<std::string> spellings() const;
    // By canonical name or alias. InputError naming the text and listing the available names when it
    // is unknown, or saying why this build lacks it.
    const RendererEntry& find(std::string_view name) const;
    // find(name).make(): throws as find() and as the renderer's constructor does.
    std::unique_ptr<VolumeRenderer> make(std::string_view name) const;
    // "cpu-raycaster: the CPU reference …; vtk-gpu: …" over the available renderers, for help texts.
    std::string help() const;

private:
    std::vector<RendererEntry> entries_;
};

}  // namespace hdrvr
