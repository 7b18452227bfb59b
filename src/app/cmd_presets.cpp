// hdrvr presets list [--json]: the TF presets `hdrvr render --tf NAME` (and the viewer) can name —
// the user's own (~/.config/hdrvr/presets) first, then the built-in ones; a user preset of the same
// name shadows the built-in one. A preset file that does not parse is named on stderr, the rest listed.
#include "app/cli.h"
#include "app/resources.h"
#include "render/io/preset_json.h"

#include <iomanip>
#include <iostream>

namespace hdrvr::cli {

void addPresetsCommand(CLI::App& app, Registry& r) {
    auto* presets = app.add_subcommand("presets", "Transfer-function presets");
    presets->require_subcommand(1);
    auto json = std::make_shared<bool>(false);
    auto* list = presets->add_subcommand("list", "List the presets --tf NAME takes: name, operator, source, description");
    list->add_flag("--json", *json, "Print one JSON object: {\"presets\": [{name, operator, description, source, file}]}");
    r.add(list, [json]() -> int {
        std::vector<std::string> problems;
        const std::vector<PresetEntry> all = listPresets(app::presetFolders(), &problems);
        for (const auto& p : problems) std::cerr << "hdrvr: warning: preset left out: " << p << "\n";
        if (*json) {
            nlohmann::json out = nlohmann::json::array();
            for (const PresetEntry& e : all)
                out.push_back({{"name", e.preset.name},
                               {"operator", toString(e.preset.op)},
                               {"description", e.preset.description},
                               {"source", e.source},
                               {"file", e.file.string()}});
            printJson({{"presets", out}});
            return kOk;
        }
        size_t width = 4;
        for (const PresetEntry& e : all) width = std::max(width, e.preset.name.size());
        for (const PresetEntry& e : all)
            std::cout << std::left << std::setw(int(width) + 2) << e.preset.name << std::setw(14) << toString(e.preset.op)
                      << std::setw(10) << e.source << e.preset.description << "\n";
        return kOk;
    });
}

}  // namespace hdrvr::cli
