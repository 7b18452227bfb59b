// hdrvr: the command-line tool. One thin subcommand per job; the work lives in the libraries.
#include "app/cli.h"
#include "app/progress_line.h"
#include "core/error.h"
#include "core/output_set.h"

#include <algorithm>
#include <iostream>
#include <streambuf>
#include <unistd.h>

#ifndef HDRVR_VERSION
#define HDRVR_VERSION "unknown"
#endif

int main(int argc, char** argv) {
    // First of all: a SIGINT or SIGTERM from here on is a cancel (exit 5), never the default death.
    hdrvr::app::cancelOnSignals();
    using namespace hdrvr::cli;
    CLI::App app{"hdrvr — volume rendering for high-dynamic-range displays, with perceptual (JND) transfer functions"};
    app.set_version_flag("--version", std::string("hdrvr ") + HDRVR_VERSION + " (built " + HDRVR_BUILD_DATE +
                                          ")\nbuilt with " + HDRVR_BUILT_WITH);
    app.require_subcommand(1);
    // Global options, also accepted after the subcommand (`hdrvr render --quiet`).
    app.fallthrough();
    bool forceProgress = false, quiet = false;
    app.add_flag("--progress", forceProgress, "Show the progress line on stderr even when it is not a terminal");
    app.add_flag("--quiet,-q", quiet, "Print nothing but errors (and what --json asks for); no progress line");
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
    addMeasureCommand(app, registry);
    addPresetsCommand(app, registry);
    addPacsCommand(app, registry);

    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        // A mistyped command ("rendr") reads as "A subcommand is required" to CLI11; say what it is.
        std::vector<std::string> names;
        std::string list;
        for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) {
            names.push_back(sub->get_name());
            list += (list.empty() ? "" : ", ") + sub->get_name();
        }
        if (argc > 1 && argv[1][0] != '-' && std::find(names.begin(), names.end(), argv[1]) == names.end()) {
            std::cerr << "hdrvr: '" << argv[1] << "' is not a command" << didYouMean(argv[1], names) << "; commands: " << list
                      << "\nRun with --help for more information.\n";
            return kUsage;
        }
        return app.exit(e) == 0 ? kOk : kUsage;
    }
    // --json keeps the progress line off unless --progress asks for it: the JSON reader wants nothing else.
    bool json = false;
    for (const CLI::App* a = &app; a;) {
        const CLI::App* next = nullptr;
        for (const CLI::App* sub : a->get_subcommands()) {
            if (const auto* opt = sub->get_option_no_throw("--json"); opt && opt->count() > 0) json = true;
            next = sub;
        }
        a = next;
    }
    hdrvr::app::startCliProgress(hdrvr::app::wantProgressLine(forceProgress, quiet, json, ::isatty(STDERR_FILENO) == 1));
    // --quiet: what the subcommands print on stdout goes nowhere, except the JSON they were asked for.
    struct NullBuffer : std::streambuf {
        int overflow(int c) override { return traits_type::not_eof(c); }
    } nullBuffer;
    std::streambuf* const stdoutBuffer = std::cout.rdbuf();
    if (quiet && !json) std::cout.rdbuf(&nullBuffer);
    struct RestoreStdout {
        std::streambuf* buffer;
        ~RestoreStdout() { std::cout.rdbuf(buffer); }
    } restoreStdout{stdoutBuffer};
    // The one place where an error becomes an exit code (README "Exit codes") and one line on stderr.
    // Commands throw the typed errors of core/error.h; what they return is success or a result
    // that is not an error.
    const auto fail = [](const char* what, int code) {
        hdrvr::app::clearCliProgress();
        std::cerr << "hdrvr: " << what << "\n";
        return code;
    };
    try {
        for (auto& [sub, action] : registry.actions)
            if (sub->parsed()) {
                const int code = action();
                hdrvr::app::clearCliProgress();
                return code;
            }
        return kUsage;
    } catch (const hdrvr::Cancelled& e) {
        return fail(e.what(), kCancelled);
    } catch (const hdrvr::UsageError& e) {
        return fail(e.what(), kUsage);
    } catch (const hdrvr::InputError& e) {
        return fail(e.what(), kInput);
    } catch (const hdrvr::OutputError& e) {
        return fail(e.what(), kOutput);
    } catch (const hdrvr::NetworkError& e) {
        return fail(e.what(), kNetwork);
    } catch (const std::exception& e) {
        return fail(e.what(), kInternal);
    }
}
