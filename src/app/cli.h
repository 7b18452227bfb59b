#pragma once
// Shared plumbing for hdrvr's subcommands: exit codes, JSON output, resource folders.
#include "core/image.h"
#include "hdr/io/profile_json.h"
#include "core/progress.h"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace hdrvr {
struct DisplayFrame;
}

namespace hdrvr::cli {

// Documented exit codes (README "Exit codes"). main() maps the typed errors of core/error.h to them;
// a command returns kOk, or a result that is not an error (bench accuracy: kInternal when the
// default settings miss their bound).
enum ExitCode : int {
    kOk = 0,
    kInternal = 1,  // a bug or an environment failure
    kUsage = 2,     // bad command line
    kInput = 3,     // bad input file or value
    kOutput = 4,    // cannot write the output
    kCancelled = 5,
    kNetwork = 6,   // a PACS node unreachable, too slow, or gone during the transfer
};

// The folders searched for NAME.json display profiles, highest priority first:
// $HDRVR_DISPLAY_PATH (colon-separated), $XDG_CONFIG_HOME/hdrvr/displays (or ~/.config/…),
// /etc/hdrvr/displays, <prefix>/share/hdrvr/displays next to the executable, and the source tree's
// resources/displays for an uninstalled build.
std::vector<std::filesystem::path> displayFolders();
std::filesystem::path resourceFolder();  // share/hdrvr or the source tree's resources
ProfileLibrary profileLibrary();

// A subcommand's action: runs after parsing; returns an exit code (see ExitCode). Errors are thrown
// (UsageError, InputError, OutputError, Cancelled) and mapped by main.
using Action = std::function<int()>;

struct Registry {
    std::vector<std::pair<CLI::App*, Action>> actions;
    void add(CLI::App* sub, Action a) { actions.emplace_back(sub, std::move(a)); }
};

// A JSON document as text, 2-space indented. Strings that are not valid UTF-8 (a file name in a
// legacy encoding) have their bad bytes replaced by U+FFFD instead of failing the whole document.
std::string jsonText(const nlohmann::json& j);
void printJson(const nlohmann::json& j);
// " (did you mean 'NAME'?)" for the name in `names` closest to a mistyped `typed`, or "" when none
// is close (edit distance above a third of its length, at least 2).
std::string didYouMean(const std::string& typed, const std::vector<std::string>& names);
// --size WIDTHxHEIGHT, both in 1..16384; throws InputError naming the value.
std::pair<int, int> parseImageSize(const std::string& text);

void addJndCommand(CLI::App& app, Registry& r);
void addDisplayCommand(CLI::App& app, Registry& r);
void addPresentCommand(CLI::App& app, Registry& r);
void addTonemapCommand(CLI::App& app, Registry& r);
void addCalibrateCommand(CLI::App& app, Registry& r);
void addBenchCommand(CLI::App& app, Registry& r);  // parent of every `bench` benchmark
void addBenchPresentCommand(CLI::App& bench, Registry& r);
void addRenderCommand(CLI::App& app, Registry& r);
void addBenchAccuracyCommand(CLI::App& bench, Registry& r);
void addBenchRenderCommand(CLI::App& bench, Registry& r);
// Tone-mapped previews at 0, +2, +4 f-stops on lcd-desktop-300, appended to `files`; `progress` sees
// "previews" counting them.
void writeExposurePreviews(const Image& luminance, const std::filesystem::path& dir, const std::string& stem,
                           nlohmann::json& files, const ProgressCallback& progress = {});
// --factorization jnd-optimal|seetzen (dual-modulation profiles), shared by present and render.
void addFactorizationOption(CLI::App* sub, std::string& value);
// A presented frame's warnings (DisplayFrame::warnings) on stderr, after clearing the progress line.
void printDisplayWarnings(const DisplayFrame& frame);
void addImportCommand(CLI::App& app, Registry& r);
void addPhantomCommand(CLI::App& app, Registry& r);
void addSlicesCommand(CLI::App& app, Registry& r);
void addMeasureCommand(CLI::App& app, Registry& r);
void addPresetsCommand(CLI::App& app, Registry& r);
void addBenchImportCommand(CLI::App& bench, Registry& r);
void addBenchPacsCommand(CLI::App& bench, Registry& r);
void addPacsCommand(CLI::App& app, Registry& r);

}  // namespace hdrvr::cli
