// hdrvr phantom --out DIR: write the built-in CT head phantom as a DICOM CT series.
#include "app/cli.h"
#include "app/progress_line.h"
#include "dicom/head_phantom.h"
#include "core/error.h"
#include "core/output_set.h"

#include <iostream>

namespace hdrvr::cli {

void addPhantomCommand(CLI::App& app, Registry& r) {
    auto* sub = app.add_subcommand("phantom", "Write the built-in CT head phantom as a DICOM CT series (hdrvr's default input)");
    auto out = std::make_shared<std::string>();
    auto overwrite = std::make_shared<bool>(false);
    auto spec = std::make_shared<dicom::HeadPhantomSpec>();
    sub->add_option("--out", *out,
                    "Folder to write CT0001.dcm … into, as one set: a new or empty folder, or an earlier phantom (replaced whole)")
        ->required();
    sub->add_flag("--overwrite", *overwrite, "Write into a folder that holds other files (same-named files are replaced)");
    sub->add_option("--size", spec->columns, "Columns and rows")->check(CLI::Range(16, 1024));
    sub->add_option("--slices", spec->slices, "Number of slices")->check(CLI::Range(2, 1024));
    r.add(sub, [out, spec, overwrite]() -> int {
        spec->rows = spec->columns;
        // Keep the 200 × 160 mm field whatever the sampling.
        spec->pixel_mm = 200.0 / spec->columns;
        spec->slice_mm = 160.0 / spec->slices;
        OutputSet set(*out, "phantom", *overwrite);
        dicom::writeHeadPhantom(set.staging(), *spec, app::cliProgress());
        set.commit(app::cliProgress());
        std::cout << "wrote " << spec->slices << " CT slices of " << spec->columns << "x" << spec->rows << " to " << *out << "\n";
        return kOk;
    });
}

}  // namespace hdrvr::cli
