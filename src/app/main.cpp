// hdrvr: the command-line tool. One thin subcommand per job; the work lives in the libraries.
#include "app/cli.h"
#include "hdr/error.h"
#include "hdr/output_set.h"

#include <iostream>

#ifndef HDRVR_VERSION
#define HDRVR_VERSION "unknown"
#endif

int main(int argc, char** argv) {
    using namespace hdrvr::cli;
    CLI::App app{"hdrvr — volume rendering for high-dynamic-range displays, with perceptual (JND) transfer functions"};
    app.set_version_flag("--version", std::string("hdrvr ") + HDRVR_VERSION + " (built " + HDRVR_BUILD_DATE +
                                          ")\nbuilt with " + HDRVR_BUILT_WITH);
    app.require_subcommand(1);
    Registry registry;
    addJndCommand(app, registry);
    addDisplayCommand(app, registry);
    addPresentCommand(app, registry);
    addTonemapCommand(app, registry);
    addCalibrateCommand(app, registry);
    addRenderCommand(app, registry);
    addBenchCommand(app, registry);
    addImportCommand(app, registry);
    addPhantomCommand(app, registry);
    addSlicesCommand(app, registry);

    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        return app.exit(e) == 0 ? kOk : kUsage;
    }
    try {
        for (auto& [sub, action] : registry.actions)
            if (sub->parsed()) return action();
        return kUsage;
    } catch (const hdrvr::Cancelled&) {
        std::cerr << "hdrvr: cancelled\n";
        return kCancelled;
    } catch (const hdrvr::OutputError& e) {
        std::cerr << "hdrvr: " << e.what() << "\n";
        return kOutput;
    } catch (const hdrvr::InputError& e) {
        std::cerr << "hdrvr: " << e.what() << "\n";
        return kInput;
    } catch (const std::exception& e) {
        std::cerr << "hdrvr: " << e.what() << "\n";
        return kInternal;
    }
}
