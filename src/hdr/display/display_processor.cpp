// The registry of display processors, keyed by the profile's JSON "kind".
#include "hdr/display/display_processor.h"

#include "core/error.h"

namespace hdrvr {

// Each kind's file (<kind>_processor.cpp) defines its processor; the build lists them
// (src/hdr/display/CMakeLists.txt writes display_processor_list.inc from the files it finds).
#define HDRVR_DISPLAY_PROCESSOR(function) const DisplayProcessor& function();
#include "display_processor_list.inc"
#undef HDRVR_DISPLAY_PROCESSOR

const std::vector<const DisplayProcessor*>& displayProcessors() {
#define HDRVR_DISPLAY_PROCESSOR(function) &function(),
    static const std::vector<const DisplayProcessor*> all = {
#include "display_processor_list.inc"
    };
#undef HDRVR_DISPLAY_PROCESSOR
    return all;
}

const DisplayProcessor* findDisplayProcessor(std::string_view name) {
    for (const DisplayProcessor* p : displayProcessors())
        if (name == p->kind().name()) return p;
    return nullptr;
}

const DisplayProcessor& displayProcessor(DisplayKind kind) {
    if (const DisplayProcessor* p = findDisplayProcessor(kind.name())) return *p;
    throw InputError(std::string("display kind '") + kind.name() + "' has no processor; known kinds: " + displayKindList());
}

std::string displayKindList() {
    std::string list;
    for (const DisplayProcessor* p : displayProcessors()) list += (list.empty() ? "" : ", ") + std::string(p->kind().name());
    return list;
}

std::vector<std::uint16_t> leftAlignedTo16Bits(const std::vector<std::uint16_t>& codes, int bits) {
    std::vector<std::uint16_t> out(codes.size());
    for (size_t i = 0; i < out.size(); ++i) out[i] = static_cast<std::uint16_t>(codes[i] << (16 - bits));
    return out;
}

std::function<double(double)> panelLuminance(const DisplayProfile& profile) {
    const double black = profile.black().cd_m2, peak = profile.peak().cd_m2, ambient = profile.ambient().cd_m2;
    return [p = profile, black, peak, ambient](double ddl) { return black + p.panelOutput(ddl) * (peak - black) + ambient; };
}

}  // namespace hdrvr
