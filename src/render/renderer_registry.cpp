#include "render/renderer_registry.h"

#include "core/error.h"

#include <algorithm>

namespace hdrvr {

RendererRegistry::RendererRegistry() {
    entries_.push_back({kCpuRaycasterName, {"cpu"}, "the CPU reference ray caster (exact emission-absorption, every operator)",
                        "", false, {}});
    entries_.push_back({kVtkGpuName, {"gpu"},
                        "the VTK GPU path: the reference's integral in a shader (needs an X server, e.g. xvfb-run -a)",
                        "this hdrvr was built without VTK", true, {}});
}

void RendererRegistry::provide(std::string_view name, std::function<std::unique_ptr<VolumeRenderer>()> make) {
    for (RendererEntry& e : entries_)
        if (e.name == name) {
            e.make = std::move(make);
            return;
        }
    throw Error("renderer registry: no row named '" + std::string(name) + "'");
}

std::vector<std::string> RendererRegistry::availableNames() const {
    std::vector<std::string> names;
    for (const RendererEntry& e : entries_)
        if (e.available()) names.push_back(e.name);
    return names;
}

std::vector<std::string> RendererRegistry::spellings() const {
    std::vector<std::string> all;
    for (const RendererEntry& e : entries_) {
        all.push_back(e.name);
        all.insert(all.end(), e.aliases.begin(), e.aliases.end());
    }
    return all;
}

const RendererEntry& RendererRegistry::find(std::string_view name) const {
    std::string valid;
    for (const std::string& n : availableNames()) valid += (valid.empty() ? "" : ", ") + n;
    for (const RendererEntry& e : entries_) {
        if (e.name != name && std::find(e.aliases.begin(), e.aliases.end(), name) == e.aliases.end()) continue;
        if (!e.available())
            throw InputError("renderer '" + std::string(name) + "' (" + e.name + ") is not in this build: " + e.missing +
                             "; expected one of " + valid);
        return e;
    }
    throw InputError("renderer '" + std::string(name) + "' is unknown; expected one of " + valid);
}

std::unique_ptr<VolumeRenderer> RendererRegistry::make(std::string_view name) const { return find(name).make(); }

std::string RendererRegistry::help() const {
    std::string help;
    for (const RendererEntry& e : entries_) {
        if (!e.available()) continue;
        help += (help.empty() ? "" : "; ") + e.name + ": " + e.description;
        for (const std::string& a : e.aliases) help += " (also '" + a + "')";
    }
    return help;
}

}  // namespace hdrvr
