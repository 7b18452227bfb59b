// The renderer registry (render/renderer_registry.h): one set of names, aliases for the CLI's older
// spellings, factories from the layer that owns each renderer, errors that list what this build has.
#include "render/renderer_registry.h"

#include "core/error.h"
#include "render/cpu/cpu_raycaster.h"

#include <gtest/gtest.h>

#include <string>

namespace hdrvr {
namespace {

RendererRegistry withCpu() {
    RendererRegistry r;
    provideCpuRenderers(r);
    return r;
}

TEST(RendererRegistry, EveryRowHasADescriptionAndTheReferenceComesFirst) {
    const RendererRegistry r;
    ASSERT_GE(r.entries().size(), 2u);
    EXPECT_EQ(r.entries().front().name, kCpuRaycasterName);
    for (const RendererEntry& e : r.entries()) {
        EXPECT_FALSE(e.description.empty()) << e.name;
        EXPECT_FALSE(e.available()) << e.name << ": no factory before a layer provides one";
    }
    EXPECT_TRUE(r.availableNames().empty());
}

TEST(RendererRegistry, NamesAndAliasesSelectTheSameRenderer) {
    const RendererRegistry r = withCpu();
    EXPECT_EQ(r.availableNames(), std::vector<std::string>{kCpuRaycasterName});
    for (const char* name : {"cpu-raycaster", "cpu"}) {
        EXPECT_EQ(r.find(name).name, kCpuRaycasterName) << name;
        EXPECT_EQ(r.make(name)->name(), kCpuRaycasterName) << name;  // the row's name is the renderer's
    }
    EXPECT_NE(r.help().find("cpu-raycaster"), std::string::npos);
}

TEST(RendererRegistry, UnknownOrMissingNamesAreErrorsListingTheAvailable) {
    const RendererRegistry r = withCpu();
    for (const char* bad : {"opengl", "", "CPU"}) {
        try {
            r.find(bad);
            ADD_FAILURE() << bad;
        } catch (const InputError& e) {
            const std::string m = e.what();
            EXPECT_NE(m.find(std::string("'") + bad + "'"), std::string::npos) << m;
            EXPECT_NE(m.find("cpu-raycaster"), std::string::npos) << m;
        }
    }
    // The VTK row without its factory (as in a build without VTK): the message says why.
    for (const char* gpu : {"vtk-gpu", "gpu"}) {
        try {
            r.find(gpu);
            ADD_FAILURE() << gpu;
        } catch (const InputError& e) {
            EXPECT_NE(std::string(e.what()).find("not in this build"), std::string::npos) << e.what();
        }
    }
    RendererRegistry again;
    EXPECT_THROW(again.provide("no-such-renderer", [] { return std::make_unique<CpuRaycaster>(); }), Error);
}

}  // namespace
}  // namespace hdrvr
