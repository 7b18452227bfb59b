// hdrvr bench accuracy: the CPU renderer's error in JND against closed forms (slab, sphere, constant
// cube) and against a converged reference (the Stanford CT head, step 1/32 voxel), for a range of step
// sizes, plain versus pre-integrated sampling (Engel et al. 2001), with render times. Prints a table,
// writes accuracy.csv and accuracy.png (p99 JND error against seconds, log-log) into --out.
#include "app/bench_scene.h"
#include "app/cli.h"
#include "app/progress_line.h"
#include "app/render_input.h"
#include "core/error.h"
#include "hdr/io/image_io.h"
#include "hdr/perception/jnd_error.h"
#include "core/output_set.h"
#include "core/parallel.h"
#include "app/sources/volume_source.h"
#include "render/analytic_scenes.h"
#include "render/auto_tf.h"
#include "render/cpu/cpu_raycaster.h"
#include "render/tf_plot.h"

#include <algorithm>
#include <cstdio>
#include <sstream>
#include <iomanip>
#include <iostream>
#include <limits>
#include <map>

namespace hdrvr::cli {
namespace fs = std::filesystem;

namespace {

struct Case {
    std::string scene, op;
    std::shared_ptr<DerivedFields> fields;
    RenderTables tables;
    Camera camera;
    Image reference;
    std::vector<std::uint8_t> mask;
    bool analytic = true;
};

struct Row {
    std::string scene, op, sampling;
    double step = 0, seconds = 0, cpu = 0;
    std::uint64_t samples = 0;
    JndErrorStats err;
    bool isDefault = false;
};

// The best of `reps` renders; `part(rep, reps)` is each one's progress.
template <typename Part>
RenderResult timed(CpuRaycaster& rc, const Case& c, RenderSettings s, int reps, const Part& part) {
    RenderResult best;
    for (int i = 0; i < reps; ++i) {
        s.progress = part(i, reps);
        RenderResult r = rc.render(*c.fields, c.tables, c.camera, s);
        if (i == 0 || r.seconds < best.seconds) best = std::move(r);
    }
    return best;
}

}  // namespace

void addBenchAccuracyCommand(CLI::App& bench, Registry& r) {
    struct Opts {
        std::string profile = "hdr-projector-2700", out = "bench-accuracy", head;
        int headSize = 160, reps = 3;
        std::vector<double> steps{2, 1, 0.5, 0.25, 0.125};
        bool json = false, noHead = false, overwrite = false;
    };
    auto o = std::make_shared<Opts>();
    o->head = std::string(HDRVR_SHARED_DATA) + "/vol_stanford_cthead";
    auto* sub = bench.add_subcommand("accuracy", "JND error against closed forms and a converged CT reference, against render time");
    sub->add_option("--profile,-p", o->profile, "Display profile the errors are measured on")->capture_default_str();
    sub->add_option("--out,-o", o->out,
                    "Folder for accuracy.csv and accuracy.png, written as one set: a new or empty folder, or an earlier "
                    "bench accuracy result (replaced whole)")
        ->capture_default_str();
    sub->add_flag("--overwrite", o->overwrite, "Write into an output folder that holds other files (same-named files are replaced)");
    sub->add_option("--head", o->head, "Stanford CT head folder")->capture_default_str();
    sub->add_option("--head-size", o->headSize, "CT head image size (square)")->capture_default_str();
    sub->add_option("--steps", o->steps, "Step sizes in voxels")->capture_default_str();
    sub->add_option("--reps", o->reps, "Timing repetitions (best of)")->capture_default_str();
    sub->add_flag("--no-head", o->noHead, "Analytic scenes only");
    sub->add_flag("--json", o->json, "Print the rows as one JSON object");
    r.add(sub, [o]() -> int {
        const auto profile = profileLibrary().load(o->profile);
        // Refuses an unusable folder before minutes of measuring, and keeps an earlier result intact
        // until the new one is complete.
        OutputSet output(o->out, "bench-accuracy", o->overwrite);
        std::vector<Case> cases;
        auto addAnalytic = [&](AnalyticScene s) {
            Case c;
            c.scene = s.name;
            c.op = toString(s.op);
            c.fields = std::make_shared<DerivedFields>(s.volume);
            c.tables = bind(s.tf, profile, s.op, *c.fields, s.bind);
            computeExpected(s, c.tables);
            c.camera = s.camera;
            c.reference = s.expected;
            c.mask = s.mask;
            cases.push_back(std::move(c));
        };
        for (double tau : {0.1, 1.0, 8.0, 64.0}) addAnalytic(slabScene(profile, tau, 48, 48));
        for (double tau : {0.1, 1.0, 8.0, 64.0}) addAnalytic(sphereScene(profile, tau, 64, 64));
        addAnalytic(constantCubeScene(profile, Operator::SumValue, 600, 24, 48));
        addAnalytic(constantCubeScene(profile, Operator::MaxValue, 600, 24, 48));

        // The progress line counts measurements: the CT head's three references, then one per row.
        const ProgressCallback progress = app::cliProgress();
        // The CT head is rendered with the value operator of each kind: the table's rows over the value.
        std::vector<const OperatorInfo*> headOps;
        for (const OperatorInfo& i : kOperators)
            if (i.operand == Operand::Value) headOps.push_back(&i);
        const auto settingsOf = [](Operator op) { return operatorInfo(op).preintegrable ? 2 : 1; };  // plain, pre-int.
        int measurements = o->noHead ? 0 : int(headOps.size());
        for (const Case& c : cases) measurements += settingsOf(c.tables.op) * int(o->steps.size());
        if (!o->noHead)
            for (const OperatorInfo* h : headOps) measurements += settingsOf(h->op) * int(o->steps.size());
        int started = 0;
        const auto nextMeasurement = [&]() {
            if (progress && !progress("bench accuracy", started, measurements, "measurements")) throw Cancelled();
            return started++;
        };
        const auto part = [&](int m) {
            return [&, m](int rep, int reps) {
                return progressPart(progress, ProgressReport::counted("bench accuracy", m, measurements, "measurements"),
                                    (m + double(rep) / reps) / measurements, (m + double(rep + 1) / reps) / measurements);
            };
        };
        CpuRaycaster rc;
        if (!o->noHead) {
            const sources::LoadedVolume in = sources::resolveVolume(o->head, "", {}, progress);
            auto fields = std::make_shared<DerivedFields>(in.volume);
            const TransferFunction dvr = stanfordHeadDvrTf(profile);
            Camera cam;
            cam.width = cam.height = o->headSize;
            cam.elevation_deg = 10;
            cam.azimuth_deg = 30;
            for (const OperatorInfo* h : headOps) {
                Case c;
                c.scene = "ct-head";
                c.op = h->name;
                c.fields = fields;
                c.tables = bind(benchTransferFunction(h->op, *fields, profile, dvr), profile, h->op, *fields);
                c.camera = cam;
                c.analytic = false;
                RenderSettings ref;
                ref.step_voxels = 1.0 / 32;
                ref.early_termination = 0;
                ref.preintegrate = true;
                ref.progress = part(nextMeasurement())(0, 1);
                c.reference = rc.render(*fields, c.tables, cam, ref).luminance;
                cases.push_back(std::move(c));
            }
        }

        std::vector<Row> rows;
        const RenderSettings defaults;
        for (const Case& c : cases) {
            const bool isMax = c.tables.kind == OperatorKind::Max, preintegrable = operatorInfo(c.tables.op).preintegrable;
            for (bool pre : {false, true}) {
                if (pre && !preintegrable) continue;  // max has no pre-integration
                for (double step : o->steps) {
                    RenderSettings s;
                    s.step_voxels = step;
                    s.preintegrate = pre;
                    const RenderResult res = timed(rc, c, s, c.analytic ? std::max(1, o->reps) : 1, part(nextMeasurement()));
                    Row row;
                    row.scene = c.scene;
                    row.op = c.op;
                    row.sampling = isMax ? "max" : pre ? "preintegrated" : "plain";
                    row.step = step;
                    row.seconds = res.seconds;
                    row.cpu = res.cpu_seconds;
                    row.samples = res.samples;
                    row.err = compareInJnd(res.luminance, c.reference, c.mask.empty() ? nullptr : &c.mask);
                    row.isDefault = step == defaults.step_voxels && (pre == defaults.preintegrate || isMax);
                    rows.push_back(row);
                }
            }
        }

        if (progress && !progress("bench accuracy", measurements, measurements, "measurements")) throw Cancelled();

        // The default's verdict and the best trade-off: the fastest setting (by CT head time, else by
        // total time) whose p99 stays under 0.5 JND on every scene — by CPU time summed over all scenes.
        // A render with a NaN or Inf pixel fails whatever its p99 over the finite ones.
        const auto p99OrFail = [](const Row& row) {
            return row.err.nonfinite ? std::numeric_limits<double>::infinity() : row.err.p99;
        };
        std::map<std::pair<std::string, double>, std::pair<double, double>> bySetting;  // → worst p99, seconds
        bool defaultOk = true;
        double defaultWorst = 0;
        for (const Row& row : rows) {
            const std::string mode = row.sampling == "max" ? "any" : row.sampling;
            for (const std::string& m : row.sampling == "max" ? std::vector<std::string>{"plain", "preintegrated"}
                                                               : std::vector<std::string>{mode}) {
                auto& e = bySetting[{m, row.step}];
                e.first = std::max(e.first, p99OrFail(row));
                e.second += row.cpu;
            }
            if (row.isDefault) {
                defaultWorst = std::max(defaultWorst, p99OrFail(row));
                defaultOk = defaultOk && p99OrFail(row) < 0.5;
            }
        }
        std::string best = "none";
        double bestTime = 1e300;
        for (const auto& [key, v] : bySetting)
            if (v.first < 0.5 && v.second < bestTime) {
                bestTime = v.second;
                best = key.first + " step " + std::to_string(key.second).substr(0, 5) + " voxel";
            }

        {
            std::ostringstream csv;
            csv << "scene,operator,sampling,step_voxels,seconds,cpu_seconds,samples,jnd_mean,jnd_p99,jnd_max,jnd_nonfinite,default\n";
            for (const Row& row : rows)
                csv << row.scene << "," << row.op << "," << row.sampling << "," << row.step << "," << row.seconds << "," << row.cpu << ","
                    << row.samples << "," << row.err.mean << "," << row.err.p99 << "," << row.err.max << ","
                    << row.err.nonfinite << "," << (row.isDefault ? 1 : 0) << "\n";
            // Plot: p99 against CPU seconds; analytic scenes (worst p99, summed time) and the CT head DVR.
            PlotSeries aPlain{{}, {230, 120, 0}, true, true, false, "ANALYTIC SCENES, PLAIN (WORST P99)"},
                aPre{{}, {0, 90, 230}, true, true, false, "ANALYTIC SCENES, PRE-INTEGRATED (WORST P99)"},
                hPlain{{}, {200, 0, 0}, true, true, false, "CT HEAD DVR, PLAIN"},
                hPre{{}, {0, 0, 140}, true, true, false, "CT HEAD DVR, PRE-INTEGRATED"};
            for (double step : o->steps) {
                double tp = 0, tq = 0, ep = 0, eq = 0;
                for (const Row& row : rows) {
                    if (row.step != step || row.scene == "ct-head" || row.sampling == "max") continue;
                    (row.sampling == "plain" ? tp : tq) += row.cpu;
                    auto& e = row.sampling == "plain" ? ep : eq;
                    e = std::max(e, row.err.p99);
                }
                aPlain.points.emplace_back(tp, std::max(ep, 1e-4));
                aPre.points.emplace_back(tq, std::max(eq, 1e-4));
                for (const Row& row : rows)
                    if (row.step == step && row.scene == "ct-head" && row.op == "dvr")
                        (row.sampling == "plain" ? hPlain : hPre).points.emplace_back(row.cpu, std::max(row.err.p99, 1e-4));
            }
            // Each curve is one sampling mode; its points are the step sizes, which the x title names
            // (a curve with no points, the CT head under --no-head, stays out of the legend).
            std::string stepList;
            for (double step : o->steps) {
                char text[32];
                std::snprintf(text, sizeof text, "%s%g", stepList.empty() ? "" : ", ", step);
                stepList += text;
            }
            std::vector<PlotSeries> curves;
            for (PlotSeries* s : {&aPlain, &aPre, &hPlain, &hPre})
                if (!s->points.empty()) curves.push_back(std::move(*s));
            const LinePlot plot = plotErrorAgainstTime(
                std::move(curves), 0.5, "CPU TIME (S), ONE POINT PER STEP: " + stepList + " VOXEL (SHORTER STEPS TAKE LONGER)",
                "P99 ERROR (JND)");
            writeFileAtomically(output.path("accuracy.csv"), csv.str());
            writePng8(output.path("accuracy.png"), plot.width(), plot.height(), 3, plot.render());
            output.commit(app::cliProgress());
        }

        if (o->json) {
            nlohmann::json j;
            j["profile"] = profile.name();
            j["rows"] = nlohmann::json::array();
            for (const Row& row : rows)
                j["rows"].push_back({{"scene", row.scene}, {"operator", row.op}, {"sampling", row.sampling},
                                     {"step_voxels", row.step}, {"seconds", row.seconds}, {"cpu_seconds", row.cpu}, {"samples", row.samples},
                                     {"jnd_error", {{"mean", row.err.mean}, {"p99", row.err.p99}, {"max", row.err.max},
                                                    {"nonfinite", row.err.nonfinite}}},
                                     {"default", row.isDefault}});
            j["default_ok"] = defaultOk;
            j["default_worst_p99"] = defaultWorst;
            j["best_tradeoff"] = best;
            printJson(j);
            return defaultOk ? kOk : kInternal;
        }
        std::cout << "bench accuracy on " << profile.name() << " (" << workerCount() << " threads); JND error against "
                  << "closed form (analytic) or step 1/32 voxel (ct-head)\n";
        std::cout << std::left << std::setw(14) << "scene" << std::setw(11) << "operator" << std::setw(14) << "sampling"
                  << std::right << std::setw(7) << "step" << std::setw(10) << "ms" << std::setw(10) << "cpu ms" << std::setw(10) << "mean" << std::setw(10)
                  << "p99" << std::setw(10) << "max" << "\n";
        for (const Row& row : rows)
            std::cout << std::left << std::setw(14) << row.scene << std::setw(11) << row.op << std::setw(14) << row.sampling
                      << std::right << std::fixed << std::setprecision(3) << std::setw(7) << row.step << std::setprecision(2)
                      << std::setw(10) << row.seconds * 1e3 << std::setw(10) << row.cpu * 1e3 << std::setprecision(4) << std::setw(10) << row.err.mean
                      << std::setw(10) << row.err.p99 << std::setw(10) << row.err.max << (row.isDefault ? "  *" : "")
                      << (row.err.nonfinite ? "  " + std::to_string(row.err.nonfinite) + " NaN/Inf pixels" : "") << "\n";
        std::cout << "default (* step " << defaults.step_voxels << " voxel, "
                  << (defaults.preintegrate ? "pre-integrated" : "plain") << "): worst p99 " << std::setprecision(3)
                  << defaultWorst << " JND — " << (defaultOk ? "under" : "NOT under") << " 0.5 JND on every scene\n"
                  << "best trade-off (least CPU time with p99 < 0.5 JND everywhere): " << best << "\n"
                  << "wrote " << (fs::path(o->out) / "accuracy.csv").string() << ", accuracy.png\n";
        return defaultOk ? kOk : kInternal;
    });
}

}  // namespace hdrvr::cli
