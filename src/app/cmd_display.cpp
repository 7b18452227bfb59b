// hdrvr display list | show NAME|FILE.json
#include "app/cli.h"
#include "hdr/perception/gsdf.h"

#include <iomanip>
#include <iostream>

namespace hdrvr::cli {

namespace {
nlohmann::json facts(const DisplayProfile& p) {
    return {{"name", p.name()},
            {"description", p.spec().description},
            {"kind", toString(p.kind())},
            {"peak_cd_m2", p.peak().cd_m2},
            {"black_cd_m2", p.black().cd_m2},
            {"ambient_cd_m2", p.ambient().cd_m2},
            {"contrast", p.contrast()},
            {"contrast_with_ambient", p.contrastWithAmbient()},
            {"jnd_min", p.jndMin().value},
            {"jnd_max", p.jndMax().value},
            {"jnd_steps", p.jndSteps()},
            // Which ends of the range needed the GSDF's extensions (outside 0.05 … 3993 cd/m²).
            {"extrapolated", {{"jnd_min", gsdfRegion(p.minLuminance()) != GsdfRegion::Standard},
                              {"jnd_max", gsdfRegion(p.maxLuminance()) != GsdfRegion::Standard}}}};
}
}  // namespace

void addDisplayCommand(CLI::App& app, Registry& r) {
    auto* sub = app.add_subcommand("display", "List and inspect display profiles");
    sub->require_subcommand(1);
    auto json = std::make_shared<bool>(false);

    auto* list = sub->add_subcommand("list", "List the display profiles found (user, site and built-in)");
    list->add_flag("--json", *json, "Print one JSON object");
    r.add(list, [json]() -> int {
        const auto lib = profileLibrary();
        nlohmann::json out = nlohmann::json::array();
        for (const auto& name : lib.names()) {
            try {
                out.push_back(facts(lib.load(name)));
            } catch (const std::exception& e) {
                out.push_back({{"name", name}, {"error", e.what()}});
            }
        }
        if (*json) {
            printJson({{"displays", out}});
            return kOk;
        }
        std::cout << std::left << std::setw(22) << "name" << std::setw(17) << "kind" << std::right << std::setw(10)
                  << "peak" << std::setw(10) << "black" << std::setw(10) << "contrast" << std::setw(8) << "JNDs" << "\n";
        for (const auto& d : out) {
            if (d.contains("error")) {
                std::cout << std::left << std::setw(22) << d["name"].get<std::string>() << "invalid: "
                          << d["error"].get<std::string>() << "\n";
                continue;
            }
            std::cout << std::left << std::setw(22) << d["name"].get<std::string>() << std::setw(17)
                      << d["kind"].get<std::string>() << std::right << std::fixed << std::setprecision(1) << std::setw(10)
                      << d["peak_cd_m2"].get<double>() << std::setprecision(3) << std::setw(10) << d["black_cd_m2"].get<double>()
                      << std::setprecision(0) << std::setw(9) << d["contrast"].get<double>() << ":1" << std::setw(6)
                      << d["jnd_steps"].get<int>() << "\n";
        }
        return kOk;
    });

    auto* show = sub->add_subcommand("show", "Show one profile's figures: luminance range, contrast, JND budget");
    auto name = std::make_shared<std::string>();
    show->add_option("profile", *name, "Profile name or path to a profile JSON file")->required();
    show->add_flag("--json", *json, "Print one JSON object");
    r.add(show, [json, name]() -> int {
        const auto p = profileLibrary().load(*name);
        const auto f = facts(p);
        if (*json) {
            printJson(f);
            return kOk;
        }
        std::cout << p.name() << " (" << toString(p.kind()) << ")";
        if (!p.spec().description.empty()) std::cout << " — " << p.spec().description;
        std::cout << "\n  luminance  " << p.black().cd_m2 << " … " << p.peak().cd_m2 << " cd/m², ambient "
                  << p.ambient().cd_m2 << " cd/m²\n  contrast   " << std::fixed << std::setprecision(0) << p.contrast()
                  << ":1 (" << p.contrastWithAmbient() << ":1 with ambient)\n" << std::setprecision(3)
                  << "  JND index  " << p.jndMin().value << " … " << p.jndMax().value << "  → " << p.jndSteps()
                  << " JND steps\n";
        return kOk;
    });
}

}  // namespace hdrvr::cli
