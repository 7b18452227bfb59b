// The `lossless` search of hdrvr bench render (app/bench_lossless.h).
#include "app/bench_lossless.h"

#include "app/bench_scene.h"
#include "app/bench_util.h"
#include "app/renderers.h"
#include "core/error.h"
#include "hdr/perception/jnd_error.h"
#include "render/cpu/cpu_raycaster.h"
#ifdef HDRVR_HAVE_VTK
#include "render/vtk/vtk_raycaster.h"
#endif

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <memory>
#include <optional>
#include <ostream>
#include <sstream>

namespace hdrvr::cli {

std::vector<LosslessFamily> losslessCandidates(OperatorKind kind) {
    const auto family = [](std::string name, bool preintegrate, bool split, std::vector<double> steps) {
        LosslessFamily f{std::move(name), {}};
        for (double step : steps) {
            RenderSettings s;
            s.step_voxels = step;
            s.preintegrate = preintegrate;
            s.split_at_cells = split;
            f.settings.push_back(s);
        }
        return f;
    };
    // The cubic march takes whole cells whatever the step: one setting, the viewer's full quality.
    const LosslessFamily cubic{"cubic cells", {fullQualitySettings(kind)}};
    if (kind == OperatorKind::Max) {  // (max ignores pre-integration)
        // Max: the viewer's full quality takes the converged render's samples from the cubic's
        // cells; the cubic's exact maximum beside it.
        RenderSettings exact = fullQualitySettings(kind);
        exact.cubic_max_step_voxels = 0;
        return {cubic, LosslessFamily{"cubic cells, exact maximum", {exact}}, family("split", false, true, {1.0, 0.5, 0.25, 0.125}),
                family("no split", false, false, {1.0, 0.5, 0.25, 0.125})};
    }
    // Step 1/8 split is the reference's sampling (with early termination for DVR): the bound's last resort.
    return {cubic, family("pre-int., split", true, true, {1.0, 0.7, 0.5, 0.35, 0.25, 0.125}),
            family("pre-int., no split", true, false, {1.0, 0.7, 0.5, 0.35, 0.25}),
            family("plain, split", false, true, {0.5, 0.25})};
}

std::string losslessLabel(const LosslessFamily& family, const RenderSettings& s) {
    std::ostringstream os;
    os << family.name;
    if (!s.cubic_cells) os << ", step " << s.step_voxels;
    else if (s.cubic_max_step_voxels > 0) os << ", samples of step " << s.cubic_max_step_voxels;
    return os.str();
}

ViewGrid parseViewGrid(const std::string& text, const std::string& option) {
    ViewGrid g;
    char x = 0;
    std::istringstream is(text);
    if (!(is >> g.azimuths >> x >> g.elevations) || x != 'x' || !is.eof() || g.azimuths < 1 || g.azimuths > 360 ||
        g.elevations < 1 || g.elevations > kMaxViewElevations)
        throw UsageError(option + " '" + text + "': expected AZxEL with AZ in 1..360 azimuths and EL in 1.." +
                         std::to_string(kMaxViewElevations) + " elevations (e.g. 8x2)");
    return g;
}

std::vector<Camera> gridViews(const ViewGrid& grid, int size) {
    std::vector<Camera> views;
    for (int e = 0; e < grid.elevations; ++e)
        for (int a = 0; a < grid.azimuths; ++a) {
            Camera c;
            c.width = c.height = size;
            c.azimuth_deg = 360.0 * a / grid.azimuths;
            c.elevation_deg = 10 + 30 * e;
            views.push_back(c);
        }
    return views;
}

std::vector<std::size_t> spreadViews(const ViewGrid& grid, int count, const std::string& option) {
    const int n = grid.azimuths * grid.elevations;
    if (count < 1 || count > n)
        throw UsageError(option + " " + std::to_string(count) + ": expected 1.." + std::to_string(n) + " (the number of views)");
    std::vector<std::size_t> out;
    for (int k = 0; k < count; ++k)
        out.push_back(static_cast<std::size_t>((k % grid.elevations) * grid.azimuths + k * grid.azimuths / count));
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
}

namespace {

// The error over several views: the mean over all their pixels, the worst view's p99, the worst pixel.
struct ViewsError {
    double sum = 0;  // of per-pixel errors (mean · compared per view)
    std::size_t compared = 0, nonfinite = 0;
    double p99 = 0, max = 0;
    std::size_t worst_view = 0;  // the view of the worst p99
    std::size_t viewCount = 0;

    void add(const JndErrorStats& e, std::size_t view) {
        sum += e.mean * static_cast<double>(e.compared);
        compared += e.compared;
        nonfinite += e.nonfinite;
        if (viewCount == 0 || e.p99 > p99) {
            p99 = e.p99;
            worst_view = view;
        }
        max = std::max(max, e.max);
        ++viewCount;
    }
    double mean() const { return compared ? sum / static_cast<double>(compared) : 0; }
    bool within() const { return nonfinite == 0 && p99 <= kLosslessP99Jnd && max <= kLosslessMaxJnd; }
    nlohmann::json json(const std::vector<Camera>& views) const {
        return {{"mean", mean()}, {"p99", p99}, {"max", max}, {"nonfinite", nonfinite},
                {"worst_view", {{"azimuth", views[worst_view].azimuth_deg}, {"elevation", views[worst_view].elevation_deg}}}};
    }
};

nlohmann::json settingJson(const LosslessFamily& f, const RenderSettings& s) {
    std::ostringstream args;
    args << "--step " << s.step_voxels << (s.preintegrate ? "" : " --plain") << (s.split_at_cells ? "" : " --no-split")
         << (s.cubic_cells ? " --cubic" : "");
    if (s.cubic_cells && s.cubic_max_step_voxels > 0) args << " --cubic-max-step " << s.cubic_max_step_voxels;
    return {{"label", losslessLabel(f, s)}, {"family", f.name}, {"step_voxels", s.step_voxels},
            {"preintegrate", s.preintegrate}, {"split_at_cells", s.split_at_cells}, {"cubic_cells", s.cubic_cells},
            {"cubic_max_step_voxels", s.cubic_max_step_voxels}, {"early_termination", s.early_termination},
            {"render_args", args.str()}};  // how `hdrvr render` takes it
}

}  // namespace

nlohmann::json benchLossless(const DerivedFields& fields, const DisplayProfile& profile,
                             const std::vector<LosslessOperator>& ops, const LosslessOptions& o,
                             const ProgressCallback& progress) {
    const std::unique_ptr<VolumeRenderer> ours = app::renderers().make(kCpuRaycasterName);
    std::vector<Camera> errorCams;
    for (std::size_t v : o.error_views) errorCams.push_back(o.views[v]);
    const bool errorsOnAll = o.error_views.size() == o.views.size();
    nlohmann::json out = nlohmann::json::object();
    const int nOps = static_cast<int>(ops.size());
    for (int oi = 0; oi < nOps; ++oi) {
        const LosslessOperator& lop = ops[static_cast<std::size_t>(oi)];
        // Each render moves the line within this operator's share (the shares are estimates: the
        // search's length depends on where the bound is met).
        double within = 0;
        const auto part = [&](double share) {
            const ProgressReport whole = ProgressReport::counted("bench render lossless", oi, nOps, "operators");
            if (progress && !progress(whole)) throw Cancelled();
            const double lo = within;
            within = std::min(0.99, within + share);
            return progressPart(progress, whole, (oi + lo) / nOps, (oi + within) / nOps);
        };
        const RenderTables t = bind(lop.tf, profile, lop.op, fields);
        std::vector<Image> refs;
        for (const Camera& c : errorCams) {
            RenderSettings s = convergedReferenceSettings();
            s.progress = part(0.4 / static_cast<double>(errorCams.size()));
            refs.push_back(ours->render(fields, t, c, s).luminance);
        }
        struct Tried {
            const LosslessFamily* family;
            RenderSettings settings;
            ViewsError err;
            std::vector<double> errorViewSeconds, seconds, cpuSeconds;
        };
        std::vector<Tried> tried;
        nlohmann::json skipped = nlohmann::json::array();
        const std::vector<LosslessFamily> families = losslessCandidates(kindOf(lop.op));
        // The fastest time on the error views of a setting within the bound so far.
        std::optional<double> bestOk;
        for (const LosslessFamily& f : families) {
            std::optional<std::string> skip;
            for (const RenderSettings& cs : f.settings) {
                if (skip) {
                    skipped.push_back({{"setting", losslessLabel(f, cs)}, {"reason", *skip}});
                    continue;
                }
                Tried tr{&f, cs, {}, {}, {}, {}};
                {
                    // One untimed 16² frame first: a setting's skip structures (built on its first
                    // render, then kept with the derived fields as the viewer keeps them for a loaded
                    // study) are not a frame's cost.
                    Camera warm = errorCams.front();
                    warm.width = warm.height = 16;
                    ours->render(fields, t, warm, cs);
                }
                for (std::size_t i = 0; i < errorCams.size(); ++i) {
                    RenderSettings s = cs;
                    s.progress = part(0.3 / (8.0 * static_cast<double>(errorCams.size())));
                    const RenderResult r = ours->render(fields, t, errorCams[i], s);
                    tr.err.add(compareInJnd(r.luminance, refs[i]), o.error_views[i]);
                    tr.errorViewSeconds.push_back(r.seconds);
                    if (errorsOnAll) {
                        tr.seconds.push_back(r.seconds);
                        tr.cpuSeconds.push_back(r.cpu_seconds);
                    }
                }
                const double ms = median(tr.errorViewSeconds);
                // Finer steps of the same kind are slower than this one, so neither case leaves them a
                // chance to be the pick.
                if (tr.err.within()) {
                    skip = "a coarser step of this kind met the bound";
                    bestOk = std::min(bestOk.value_or(ms), ms);
                } else if (bestOk && ms >= *bestOk) {
                    skip = "a coarser step of this kind was already slower than a setting within the bound";
                }
                tried.push_back(std::move(tr));
            }
        }
        // Those within the bound and within 20 % of the fastest of them on the error views (too few
        // renders to rank closer ones) are timed over every view, one fresh render each, unless the
        // error views were all of them.
        for (Tried& tr : tried) {
            if (!tr.err.within() || !tr.seconds.empty() || median(tr.errorViewSeconds) > 1.2 * *bestOk) continue;
            for (const Camera& c : o.views) {
                RenderSettings s = tr.settings;
                s.progress = part(0.2 / (3.0 * static_cast<double>(o.views.size())));
                const RenderResult r = ours->render(fields, t, c, s);
                tr.seconds.push_back(r.seconds);
                tr.cpuSeconds.push_back(r.cpu_seconds);
            }
        }
        const Tried* pick = nullptr;
        nlohmann::json candidates = nlohmann::json::array();
        for (const Tried& tr : tried) {
            const bool ok = tr.err.within();
            if (ok && !tr.seconds.empty() && (!pick || median(tr.seconds) < median(pick->seconds))) pick = &tr;
            candidates.push_back({{"setting", settingJson(*tr.family, tr.settings)},
                                  {"ms", 1e3 * median(tr.seconds.empty() ? tr.errorViewSeconds : tr.seconds)},
                                  {"timed_views", tr.seconds.empty() ? tr.errorViewSeconds.size() : tr.seconds.size()},
                                  {"mean", tr.err.mean()}, {"p99", tr.err.p99}, {"max", tr.err.max},
                                  {"nonfinite", tr.err.nonfinite}, {"ok", ok}});
        }
        nlohmann::json entry = {{"tf", lop.tf_label}, {"candidates", candidates}, {"skipped_finer", skipped}};
        if (pick) {
            entry["setting"] = settingJson(*pick->family, pick->settings);
            entry["ms"] = 1e3 * median(pick->seconds);
            entry["cpu_ms"] = 1e3 * median(pick->cpuSeconds);
            entry["jnd_error"] = pick->err.json(o.views);
        } else {
            entry["setting"] = nullptr;
            entry["ms"] = nullptr;
            entry["jnd_error"] = nullptr;
            entry["no_setting_reason"] = "no candidate met p99 ≤ 1 and max ≤ 5 JND";
        }
        // VTK's fixed-point mapper at step 1 (its default sample distance), one timed render per view
        // after its first (upload and conversion, excluded as in the rows above).
        std::optional<std::string> noVtk;
        if (!o.vtk) noVtk = o.no_vtk_reason;
        else if (kindOf(lop.op) == OperatorKind::Sum) noVtk = "VTK offers no sum peer (its ADDITIVE blend clamps at 1)";
#ifdef HDRVR_HAVE_VTK
        if (!noVtk) {
            std::vector<double> seconds;
            ViewsError vtkErr;
            try {
                for (std::size_t v = 0; v < o.views.size(); ++v) {
                    part(0.1 / static_cast<double>(o.views.size()));
                    VtkRaycaster peer(VtkRaycaster::Mapper::FixedPointCpu, 1);
                    RenderSettings s;
                    s.step_voxels = 1;
                    const RenderResult r = peer.render(fields, t, o.views[v], s);
                    seconds.push_back(r.seconds);
                    const auto e = std::find(o.error_views.begin(), o.error_views.end(), v);
                    if (e != o.error_views.end())
                        vtkErr.add(compareInJnd(r.luminance, refs[static_cast<std::size_t>(e - o.error_views.begin())]), v);
                }
                entry["vtk_ms"] = 1e3 * median(seconds);
                entry["vtk_jnd_error"] = vtkErr.json(o.views);
                if (pick) entry["ratio"] = median(seconds) / std::max(1e-9, median(pick->seconds));
            } catch (const Cancelled&) {
                throw;
            } catch (const Error& e) {
                noVtk = std::string("VTK failed: ") + e.what();
            }
        }
#else
        if (!noVtk) noVtk = "built without VTK";
#endif
        if (noVtk) {
            entry["vtk_ms"] = nullptr;
            entry["ratio"] = nullptr;
            entry["vtk_reason"] = *noVtk;
        } else if (!pick) {
            entry["ratio"] = nullptr;
        }
        out[toString(lop.op)] = entry;
    }
    return out;
}

void printLossless(const nlohmann::json& lossless, std::ostream& os) {
    const auto num = [](const nlohmann::json& j, int precision) {
        if (j.is_null()) return std::string("-");
        std::ostringstream s;
        s << std::fixed << std::setprecision(precision) << j.get<double>();
        return s.str();
    };
    os << std::defaultfloat << std::setprecision(6) << "lossless (fastest setting with p99 <= " << kLosslessP99Jnd << " and max <= " << kLosslessMaxJnd
       << " JND on every error view; ms = median over the views; ratio = vtk ms / ms):\n";
    // In the order of kOperators (a JSON object keeps its keys sorted).
    std::vector<std::pair<std::string, const nlohmann::json*>> entries;
    for (const OperatorInfo& i : kOperators)
        if (lossless.contains(i.name)) entries.emplace_back(i.name, &lossless[i.name]);
    for (const auto& [op, ep] : entries) {
        const nlohmann::json& e = *ep;
        os << "  " << std::left << std::setw(13) << op << std::setw(34)
           << (e["setting"].is_null() ? std::string("(none)") : e["setting"]["label"].get<std::string>()) << std::right
           << std::setw(9) << num(e["ms"], 1) << " ms  vtk " << std::setw(8) << num(e["vtk_ms"], 1) << " ms  ratio "
           << std::setw(5) << num(e["ratio"], 2) << "  mean/p99/max "
           << (e["jnd_error"].is_null() ? std::string("-")
                                        : num(e["jnd_error"]["mean"], 3) + "/" + num(e["jnd_error"]["p99"], 3) + "/" +
                                              num(e["jnd_error"]["max"], 2))
           << " JND";
        if (e.contains("vtk_jnd_error")) os << "  (vtk p99/max " << num(e["vtk_jnd_error"]["p99"], 1) << "/" << num(e["vtk_jnd_error"]["max"], 1) << ")";
        if (e.contains("vtk_reason")) os << "  (no VTK: " << e["vtk_reason"].get<std::string>() << ")";
        os << "\n";
    }
    os << "lossless candidates (coarse to fine per kind; ms: median over the views it was timed on):\n";
    for (const auto& [op, ep] : entries) {
        const nlohmann::json& e = *ep;
        os << "  " << op << " (TF: " << e["tf"].get<std::string>() << ")\n";
        for (const auto& c : e["candidates"])
            os << "    " << std::left << std::setw(34) << c["setting"]["label"].get<std::string>() << std::right << std::setw(9)
               << num(c["ms"], 1) << " ms (" << c["timed_views"].get<int>() << " views)  mean " << num(c["mean"], 3) << "  p99 "
               << std::setw(7) << num(c["p99"], 3) << "  max " << std::setw(7) << num(c["max"], 2)
               << (c["nonfinite"].get<std::size_t>() ? "  non-finite pixels" : "") << (c["ok"].get<bool>() ? "  ok" : "") << "\n";
        for (const auto& s : e["skipped_finer"])
            os << "    " << std::left << std::setw(34) << s["setting"].get<std::string>() << std::right << " skipped: " << s["reason"].get<std::string>() << "\n";
    }
}

}  // namespace hdrvr::cli
