#include "hdr/io/profile_json.h"

#include "hdr/display/display_processor.h"
#include "core/error.h"
#include "core/text_file.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <fstream>
#include <set>
#include <sstream>

namespace hdrvr {
namespace {

using nlohmann::json;

// Reads one JSON object field by field, refusing missing, mistyped and unknown fields by name.
class Fields {
public:
    Fields(const json& j, std::string where, std::string origin)
        : j_(j), where_(std::move(where)), origin_(std::move(origin)) {
        if (!j_.is_object()) fail(where_.empty() ? "the document" : where_, "is not a JSON object");
    }
    ~Fields() noexcept(false) {
        if (std::uncaught_exceptions()) return;
        for (auto it = j_.begin(); it != j_.end(); ++it) {
            if (!seen_.count(it.key())) {
                std::string valid;
                for (const auto& s : known_) valid += (valid.empty() ? "" : ", ") + s;
                fail(path(it.key()), "is not a known field; valid fields here: " + valid);
            }
        }
    }
    bool has(const std::string& k) {
        known_.insert(k);
        seen_.insert(k);
        return j_.contains(k);
    }
    const json& get(const std::string& k) {
        if (!has(k)) fail(path(k), "is missing");
        return j_.at(k);
    }
    double number(const std::string& k) {
        const json& v = get(k);
        if (!v.is_number()) fail(path(k), "is " + v.dump() + "; expected a number");
        return v.get<double>();
    }
    double number(const std::string& k, double fallback) { return has(k) ? number(k) : fallback; }
    int integer(const std::string& k, int fallback) {
        if (!has(k)) return fallback;
        const json& v = j_.at(k);
        if (!v.is_number_integer()) fail(path(k), "is " + v.dump() + "; expected an integer");
        return v.get<int>();
    }
    std::string text(const std::string& k) {
        const json& v = get(k);
        if (!v.is_string()) fail(path(k), "is " + v.dump() + "; expected a string");
        return v.get<std::string>();
    }
    std::string text(const std::string& k, const std::string& fallback) { return has(k) ? text(k) : fallback; }
    std::pair<double, double> pair(const std::string& k) {
        const json& v = get(k);
        if (!v.is_array() || v.size() != 2 || !v[0].is_number() || !v[1].is_number())
            fail(path(k), "is " + v.dump() + "; expected [number, number]");
        return {v[0].get<double>(), v[1].get<double>()};
    }
    std::string path(const std::string& k) const { return where_.empty() ? k : where_ + "." + k; }
    [[noreturn]] void fail(const std::string& field, const std::string& what) const {
        throw InputError("display profile " + origin_ + ": " + field + " " + what);
    }

private:
    const json& j_;
    std::string where_, origin_;
    std::set<std::string> seen_, known_;
};

template <typename E>
E choose(Fields& f, const std::string& field, const std::string& value,
         std::initializer_list<std::pair<const char*, E>> options) {
    std::string valid;
    for (const auto& [name, e] : options) {
        if (value == name) return e;
        valid += (valid.empty() ? "" : ", ") + std::string(name);
    }
    f.fail(f.path(field), "'" + value + "' is not one of: " + valid);
}

// The kind as the registry names it; an unknown one is refused with the registered kinds.
DisplayKind displayKindNamed(Fields& f, const std::string& value) {
    if (const DisplayProcessor* p = findDisplayProcessor(value)) return p->kind();
    f.fail(f.path("kind"), "'" + value + "' is not one of: " + displayKindList());
}

Chromaticity chroma(Fields& f, const std::string& k) {
    auto [x, y] = f.pair(k);
    return {x, y};
}

}  // namespace

DisplayProfile parseDisplayProfile(const std::string& text, const std::string& origin) {
    json doc;
    try {
        doc = json::parse(text);
    } catch (const json::exception& e) {
        // e.g. a number out of double's range (1e999) is not a parse error but out_of_range.
        throw InputError("display profile " + origin + ": not valid JSON (" + e.what() + ")");
    }
    DisplayProfileSpec s;
    {
        Fields top(doc, "", origin);
        s.name = top.text("name");
        s.description = top.text("description", "");
        s.kind = displayKindNamed(top, top.text("kind"));
        s.peak_cd_m2 = top.number("peak_cd_m2");
        s.black_cd_m2 = top.number("black_cd_m2");
        s.ambient_cd_m2 = top.number("ambient_cd_m2", 0.0);
        if (top.has("primaries")) {
            Fields p(doc.at("primaries"), "primaries", origin);
            s.primaries.red = chroma(p, "red");
            s.primaries.green = chroma(p, "green");
            s.primaries.blue = chroma(p, "blue");
            s.primaries.white = chroma(p, "white");
        }
        {
            Fields p(top.get("panel"), "panel", origin);
            s.panel.model = choose(p, "response", p.text("response"),
                                   {std::pair{"gamma", PanelResponse::Model::Gamma},
                                    std::pair{"gsdf", PanelResponse::Model::Gsdf},
                                    std::pair{"table", PanelResponse::Model::Table}});
            s.panel.bits = p.integer("bits", 8);
            s.panel.gamma = p.number("gamma", 2.2);
            s.panel.contrast = p.number("contrast", 1000.0);
            if (p.has("table")) {
                const json& t = doc.at("panel").at("table");
                if (!t.is_array()) p.fail("panel.table", "is not an array of [ddl, cd/m²] pairs");
                for (size_t i = 0; i < t.size(); ++i) {
                    if (!t[i].is_array() || t[i].size() != 2 || !t[i][0].is_number() || !t[i][1].is_number())
                        p.fail("panel.table[" + std::to_string(i) + "]", "is " + t[i].dump() + "; expected [ddl, cd/m²]");
                    s.panel.table.emplace_back(t[i][0].get<double>(), t[i][1].get<double>());
                }
            }
        }
        if (top.has("backlight")) {
            Fields b(doc.at("backlight"), "backlight", origin);
            Backlight bl;
            bl.type = choose(b, "type", b.text("type"),
                             {std::pair{"led", Backlight::Type::Led}, std::pair{"projector", Backlight::Type::Projector}});
            const json& r = b.get("resolution");
            if (!r.is_array() || r.size() != 2 || !r[0].is_number_integer() || !r[1].is_number_integer())
                b.fail("backlight.resolution", "is " + r.dump() + "; expected [columns, rows]");
            bl.cols = r[0].get<int>();
            bl.rows = r[1].get<int>();
            bl.drive_bits = b.integer("drive_bits", 8);
            bl.encoding = b.has("encoding")
                              ? choose(b, "encoding", b.text("encoding"),
                                       {std::pair{"grey8", BacklightEncoding::Grey8}, std::pair{"grey10", BacklightEncoding::Grey10},
                                        std::pair{"rg16", BacklightEncoding::Rg16}})
                              : defaultBacklightEncoding(bl.drive_bits);
            bl.leak = b.number("leak", 0.0);
            Fields psf(b.get("psf"), "backlight.psf", origin);
            bl.psf_sigma = psf.number("sigma", 1.0);
            bl.psf_radial_step = psf.number("radial_step", 0.25);
            if (psf.has("radial")) {
                const json& w = doc.at("backlight").at("psf").at("radial");
                if (!w.is_array()) psf.fail("backlight.psf.radial", "is not an array of weights");
                for (size_t i = 0; i < w.size(); ++i) {
                    if (!w[i].is_number())
                        psf.fail("backlight.psf.radial[" + std::to_string(i) + "]", "is " + w[i].dump() + "; expected a number");
                    bl.psf_radial.push_back(w[i].get<double>());
                }
            }
            s.backlight = bl;
        }
        if (top.has("calibration")) {
            Fields c(doc.at("calibration"), "calibration", origin);
            CalibrationLut cal;
            cal.function = c.text("function");
            cal.input_bits = c.integer("input_bits", 8);
            cal.date = c.text("date", "");
            cal.measurements = c.text("measurements", "");
            cal.display_class = c.text("class", "");
            if (c.has("max_deviation_percent")) cal.max_deviation_percent = c.number("max_deviation_percent");
            if (c.has("predicted_max_deviation_percent"))
                cal.predicted_max_deviation_percent = c.number("predicted_max_deviation_percent");
            const json& t = c.get("lut");
            if (!t.is_array()) c.fail("calibration.lut", "is not an array of drive levels");
            cal.lut.reserve(t.size());
            for (size_t i = 0; i < t.size(); ++i) {
                if (!t[i].is_number_integer())
                    c.fail("calibration.lut[" + std::to_string(i) + "]", "is " + t[i].dump() + "; expected an integer drive level");
                cal.lut.push_back(t[i].get<int>());
            }
            s.calibration = std::move(cal);
        }
        if (top.has("pq")) {
            Fields q(doc.at("pq"), "pq", origin);
            s.pq.bits = q.integer("bits", 10);
            s.pq.narrow_range = choose(q, "range", q.text("range", "full"),
                                       {std::pair{"full", false}, std::pair{"narrow", true}});
        }
    }
    try {
        return DisplayProfile(std::move(s));
    } catch (const InputError& e) {
        throw InputError(std::string(e.what()) + " (in " + origin + ")");
    }
}

DisplayProfile loadDisplayProfile(const std::filesystem::path& file) {
    return parseDisplayProfile(readTextInput(file, "display profile"), file.string());
}

std::string displayProfileToJson(const DisplayProfile& profile) {
    const auto& s = profile.spec();
    const DisplayProcessor& processor = displayProcessor(profile);
    json j;
    j["name"] = s.name;
    if (!s.description.empty()) j["description"] = s.description;
    j["kind"] = toString(s.kind);
    j["peak_cd_m2"] = s.peak_cd_m2;
    j["black_cd_m2"] = s.black_cd_m2;
    j["ambient_cd_m2"] = s.ambient_cd_m2;
    const auto xy = [](Chromaticity c) { return json::array({c.x, c.y}); };
    j["primaries"] = {{"red", xy(s.primaries.red)}, {"green", xy(s.primaries.green)},
                      {"blue", xy(s.primaries.blue)}, {"white", xy(s.primaries.white)}};
    json panel;
    panel["response"] = s.panel.model == PanelResponse::Model::Gamma  ? "gamma"
                        : s.panel.model == PanelResponse::Model::Gsdf ? "gsdf"
                                                                      : "table";
    panel["bits"] = s.panel.bits;
    if (s.panel.model == PanelResponse::Model::Gamma) panel["gamma"] = s.panel.gamma;
    if (processor.writesProfileField("panel.contrast")) panel["contrast"] = s.panel.contrast;
    if (!s.panel.table.empty()) {
        json t = json::array();
        for (auto [d, L] : s.panel.table) t.push_back({d, L});
        panel["table"] = t;
    }
    j["panel"] = panel;
    if (s.backlight) {
        const auto& b = *s.backlight;
        json psf;
        if (b.psf_radial.empty()) psf["sigma"] = b.psf_sigma;
        else {
            psf["radial"] = b.psf_radial;
            psf["radial_step"] = b.psf_radial_step;
        }
        j["backlight"] = {{"type", b.type == Backlight::Type::Led ? "led" : "projector"},
                          {"resolution", {b.cols, b.rows}},
                          {"drive_bits", b.drive_bits},
                          {"encoding", toString(b.encoding)},
                          {"leak", b.leak},
                          {"psf", psf}};
    }
    if (s.calibration) {
        const auto& c = *s.calibration;
        json cal;
        cal["function"] = c.function;
        cal["input_bits"] = c.input_bits;
        if (!c.date.empty()) cal["date"] = c.date;
        if (!c.measurements.empty()) cal["measurements"] = c.measurements;
        if (!c.display_class.empty()) cal["class"] = c.display_class;
        if (c.max_deviation_percent) cal["max_deviation_percent"] = *c.max_deviation_percent;
        if (c.predicted_max_deviation_percent) cal["predicted_max_deviation_percent"] = *c.predicted_max_deviation_percent;
        cal["lut"] = c.lut;
        j["calibration"] = cal;
    }
    if (processor.writesProfileField("pq"))
        j["pq"] = {{"bits", s.pq.bits}, {"range", s.pq.narrow_range ? "narrow" : "full"}};
    return j.dump(2) + "\n";
}

ProfileLibrary::ProfileLibrary(std::vector<std::filesystem::path> folders) : folders_(std::move(folders)) {}

DisplayProfile ProfileLibrary::load(const std::string& nameOrFile) const {
    namespace fs = std::filesystem;
    const fs::path asPath(nameOrFile);
    if (asPath.extension() == ".json" || nameOrFile.find('/') != std::string::npos) return loadDisplayProfile(asPath);
    for (const auto& dir : folders_) {
        const fs::path f = dir / (nameOrFile + ".json");
        std::error_code ec;
        if (fs::is_regular_file(f, ec)) return loadDisplayProfile(f);
    }
    std::string known;
    for (const auto& n : names()) known += (known.empty() ? "" : ", ") + n;
    throw InputError("display profile '" + nameOrFile + "' is unknown; known profiles: " + known);
}

std::vector<std::string> ProfileLibrary::names() const {
    namespace fs = std::filesystem;
    std::set<std::string> out;
    for (const auto& dir : folders_) {
        std::error_code ec;
        if (!fs::is_directory(dir, ec)) continue;
        for (const auto& e : fs::directory_iterator(dir, ec))
            if (e.path().extension() == ".json") out.insert(e.path().stem().string());
    }
    return {out.begin(), out.end()};
}

}  // namespace hdrvr
