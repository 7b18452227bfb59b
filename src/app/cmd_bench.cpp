// hdrvr bench …: benchmarks that print figures and ratios against a peer measured in the same run.
// Each benchmark lives in its own cmd_bench_*.cpp and registers under this parent.
#include "app/cli.h"

namespace hdrvr::cli {

void addBenchCommand(CLI::App& app, Registry& r) {
    auto* bench = app.add_subcommand("bench", "Benchmarks: speed and accuracy figures against peers, measured in one run");
    bench->require_subcommand(1);
    // One line per benchmark family:
    addBenchPresentCommand(*bench, r);
    addBenchImportCommand(*bench, r);
    addBenchPacsCommand(*bench, r);
    addBenchAccuracyCommand(*bench, r);
    addBenchRenderCommand(*bench, r);
}

}  // namespace hdrvr::cli
