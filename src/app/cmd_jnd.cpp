// hdrvr jnd: the GSDF both ways, with the region (standard or extension) that produced the value.
#include "app/cli.h"
#include "core/error.h"
#include "hdr/perception/gsdf.h"

#include <iomanip>
#include <iostream>
#include <optional>

namespace hdrvr::cli {

namespace {
const char* regionName(GsdfRegion r) {
    switch (r) {
        case GsdfRegion::Below: return "extension-below (de Vries-Rose, < 0.05 cd/m2)";
        case GsdfRegion::Standard: return "standard (PS3.14)";
        case GsdfRegion::Above: return "extension-above (Eq. 1 continued, > 3993 cd/m2)";
    }
    return "?";
}
}  // namespace

void addJndCommand(CLI::App& app, Registry& r) {
    auto* sub = app.add_subcommand("jnd", "Convert between luminance (cd/m²) and the DICOM GSDF JND index");
    struct Opts {
        std::optional<double> luminance, index;
        bool json = false;
    };
    auto o = std::make_shared<Opts>();
    auto* lum = sub->add_option("--luminance,-L", o->luminance, "Luminance in cd/m² (>= 0)");
    auto* idx = sub->add_option("--index,-j", o->index, "JND index");
    lum->excludes(idx);
    sub->add_flag("--json", o->json, "Print one JSON object");
    r.add(sub, [o, sub]() -> int {
        if (!o->luminance && !o->index) throw CLI::RequiredError("--luminance or --index");
        if (o->luminance) {
            const double L = *o->luminance;
            if (!(L >= 0) || !std::isfinite(L))
                throw InputError("--luminance " + std::to_string(L) + " is not a finite value >= 0 cd/m²");
            const double j = gsdfIndex({L}).value;
            const auto region = gsdfRegion({L});
            if (o->json) {
                printJson({{"luminance_cd_m2", L}, {"jnd", j}, {"extrapolated", region != GsdfRegion::Standard}});
            } else {
                std::cout << std::setprecision(10) << L << " cd/m² = JND index " << j << "  [" << regionName(region) << "]\n";
            }
        } else {
            const double j = *o->index;
            if (!std::isfinite(j)) throw InputError("--index " + std::to_string(j) + " is not a finite JND index");
            const double L = gsdfLuminance({j}).cd_m2;
            const auto region = gsdfRegion({L});
            if (o->json) {
                printJson({{"jnd", j}, {"luminance_cd_m2", L}, {"extrapolated", region != GsdfRegion::Standard}});
            } else {
                std::cout << std::setprecision(10) << "JND index " << j << " = " << L << " cd/m²  [" << regionName(region) << "]\n";
            }
        }
        (void)sub;
        return kOk;
    });
}

}  // namespace hdrvr::cli
