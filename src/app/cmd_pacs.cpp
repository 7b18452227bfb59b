// hdrvr pacs nodes [--json]                       the archive nodes of the site configuration
// hdrvr pacs echo NODE                             C-ECHO; DICOMweb: a QIDO-RS search (limit=1)
// hdrvr pacs find NODE [keys…] [--json]            C-FIND, study and series level (Study Root); QIDO-RS
// hdrvr pacs get NODE --study UID [--series UID] --out DIR      C-GET into DIR; WADO-RS
// hdrvr pacs move NODE --study UID [--series UID] --out DIR     C-MOVE to hdrvr's own C-STORE SCP
// hdrvr pacs send NODE FILES|DIR…                  C-STORE; STOW-RS
// NODE is a configured node's name, inline AET@HOST:PORT, or an http(s):// DICOMweb base URL; both
// kinds give the same output. The work is in src/dicom/net.
#include "app/cli.h"
#include "app/progress_line.h"
#include "app/resources.h"
#include "core/error.h"
#include "dicom/net/dimse_client.h"
#include "dicom/net/pacs_config.h"

#include <iomanip>
#include <iostream>

namespace hdrvr::cli {
namespace fs = std::filesystem;
using namespace hdrvr::dicom::net;

namespace {

// The site's file, then the user's: the user's nodes and settings shadow the site's.
PacsConfig siteConfig() { return loadPacsConfig(app::pacsConfigFiles()); }

struct NodeOptions {
    std::string node, callingAet;
    double timeout_s = 0;
};

void addNodeOptions(CLI::App* sub, NodeOptions& o) {
    sub->add_option("node", o.node, "A configured node's name (hdrvr pacs nodes), AET@HOST:PORT, or a DICOMweb base URL http(s)://…")->required();
    sub->add_option("--calling-aet", o.callingAet, "hdrvr's own AE title for this call (default: ae_title of pacs.json, else HDRVR)");
    sub->add_option("--timeout", o.timeout_s, "Seconds to wait to connect and for each answer (default: timeouts_s of pacs.json)")
        ->check(CLI::Range(0.001, 86400.0));
}

struct Target {
    PacsNode node;
    DimseSettings settings;
};

Target target(const NodeOptions& o) {
    const PacsConfig config = siteConfig();
    Target t{resolveNode(config, o.node), {}};
    if (const std::string w = plainHttpCredentialsWarning(t.node); !w.empty()) std::cerr << "hdrvr: warning: " << w << "\n";
    t.settings.callingAeTitle = o.callingAet.empty() ? config.aeTitle : o.callingAet;
    t.settings.timeouts = config.timeouts;
    t.settings.scpPort = config.scpPort;
    if (o.timeout_s > 0) t.settings.timeouts = {o.timeout_s, o.timeout_s, o.timeout_s};
    return t;
}

// --date FROM-TO (YYYYMMDD, either end open: "20240101-", "-20241231"), or one day.
void parseDateRange(const std::string& text, StudyQuery& q) {
    if (text.empty()) return;
    const size_t dash = text.find('-');
    q.dateFrom = dash == std::string::npos ? text : text.substr(0, dash);
    q.dateTo = dash == std::string::npos ? text : text.substr(dash + 1);
    const auto ok = [](const std::string& d) {
        return d.empty() || (d.size() == 8 && std::all_of(d.begin(), d.end(), [](char c) { return c >= '0' && c <= '9'; }));
    };
    if (!ok(q.dateFrom) || !ok(q.dateTo) || (q.dateFrom.empty() && q.dateTo.empty()))
        throw InputError("--date '" + text + "' is not YYYYMMDD or FROM-TO with FROM and TO YYYYMMDD (either may be left out)");
}

nlohmann::json optionalJson(const std::optional<int>& v) { return v ? nlohmann::json(*v) : nlohmann::json(nullptr); }

struct RetrieveOptions {
    NodeOptions node;
    std::string study, series, out;
    int scpPort = 0;
    bool json = false;
};

void addRetrieveCommand(CLI::App* pacs, Registry& r, const char* name, const char* help, bool move) {
    auto* sub = pacs->add_subcommand(name, help);
    auto o = std::make_shared<RetrieveOptions>();
    addNodeOptions(sub, o->node);
    sub->add_option("--study", o->study, "Study Instance UID")->required();
    sub->add_option("--series", o->series, "Series Instance UID (default: the whole study)");
    sub->add_option("--out", o->out, "Folder for the instances (SOP_INSTANCE_UID.dcm); those already there are not fetched again")
        ->required();
    if (move)
        sub->add_option("--scp-port", o->scpPort, "Port of hdrvr's C-STORE SCP during the move (default: scp_port of pacs.json)")
            ->check(CLI::Range(1, 65535));
    sub->add_flag("--json", o->json, "Print one JSON object: {expected, received, present, failed, out}");
    r.add(sub, [o, move]() -> int {
        Target t = target(o->node);
        if (o->scpPort) t.settings.scpPort = o->scpPort;
        const RetrieveResult res = move ? moveStudy(t.node, t.settings, o->study, o->series, o->out, app::cliProgress())
                                        : getStudy(t.node, t.settings, o->study, o->series, o->out, app::cliProgress());
        if (o->json) {
            printJson({{"expected", res.expected},
                       {"received", res.received},
                       {"present", res.present},
                       {"failed", res.failed},
                       {"out", o->out}});
            return kOk;
        }
        std::cout << res.received << " instances received, " << res.present << " already present, of " << res.expected << " in "
                  << o->out << "\n";
        return kOk;
    });
}

}  // namespace

void addPacsCommand(CLI::App& app, Registry& r) {
    auto* pacs = app.add_subcommand("pacs", "Query, retrieve from and send to a PACS (DIMSE or DICOMweb)");
    pacs->require_subcommand(1);

    {
        auto* sub = pacs->add_subcommand("nodes", "List the configured archive nodes (/etc/hdrvr/pacs.json, ~/.config/hdrvr/pacs.json)");
        auto json = std::make_shared<bool>(false);
        sub->add_flag("--json", *json, "Print one JSON object");
        r.add(sub, [json]() -> int {
            const PacsConfig c = siteConfig();
            if (*json) {
                nlohmann::json nodes = nlohmann::json::array();
                for (const PacsNode& n : c.nodes) {
                    nlohmann::json j = {{"name", n.name}, {"source", n.source.string()}};
                    if (n.isDimse()) {
                        j["ae_title"] = n.aeTitle;
                        j["host"] = n.host;
                        j["port"] = n.port;
                    } else {
                        j["url"] = n.url;
                    }
                    if (!n.credentials.empty()) j["credentials"] = n.credentials.string();
                    if (n.tls) {
                        nlohmann::json tls = nlohmann::json::object();
                        if (!n.tls->caFile.empty()) tls["ca_file"] = n.tls->caFile.string();
                        if (!n.tls->certificate.empty()) tls["certificate"] = n.tls->certificate.string();
                        if (!n.tls->privateKey.empty()) tls["private_key"] = n.tls->privateKey.string();
                        j["tls"] = tls;
                    }
                    nodes.push_back(std::move(j));
                }
                nlohmann::json files = nlohmann::json::array();
                for (const auto& f : c.files) files.push_back(f.string());
                printJson({{"ae_title", c.aeTitle},
                           {"scp_port", c.scpPort},
                           {"timeouts_s", {{"connect", c.timeouts.connect_s}, {"acse", c.timeouts.acse_s}, {"dimse", c.timeouts.dimse_s}}},
                           {"nodes", nodes},
                           {"files", files}});
                return kOk;
            }
            std::cout << "hdrvr: AE title " << c.aeTitle << ", C-STORE SCP port " << c.scpPort << "\n";
            if (c.nodes.empty()) std::cout << "no nodes configured (/etc/hdrvr/pacs.json, ~/.config/hdrvr/pacs.json)\n";
            for (const PacsNode& n : c.nodes) {
                std::cout << std::left << std::setw(16) << n.name << " ";
                if (n.isDimse())
                    std::cout << n.aeTitle << "@" << n.host << ":" << n.port;
                else
                    std::cout << n.url;
                if (n.isDimse() && n.tls) std::cout << " (TLS)";
                std::cout << "  (" << n.source.string() << ")\n";
            }
            return kOk;
        });
    }
    {
        auto* sub = pacs->add_subcommand("echo", "Check a node answers (C-ECHO; DICOMweb: a QIDO-RS search for one study)");
        auto o = std::make_shared<NodeOptions>();
        addNodeOptions(sub, *o);
        r.add(sub, [o]() -> int {
            const Target t = target(*o);
            echo(t.node, t.settings);
            std::cout << "node '" << t.node.name << "' answered " << (t.node.isDimse() ? "the C-ECHO" : "a QIDO-RS search") << "\n";
            return kOk;
        });
    }
    {
        auto* sub = pacs->add_subcommand("find", "Search a node for studies and their series (C-FIND, Study Root; DICOMweb: QIDO-RS)");
        struct Opts {
            NodeOptions node;
            StudyQuery q;
            std::string date;
            size_t max = 1000;
            bool json = false, phi = false;
        };
        auto o = std::make_shared<Opts>();
        addNodeOptions(sub, o->node);
        sub->add_option("--patient-id", o->q.patientId, "Patient ID");
        sub->add_option("--patient-name", o->q.patientName, "Patient name (wildcards * and ?)");
        sub->add_option("--date", o->date, "Study date YYYYMMDD, or a range FROM-TO (either end may be left out)");
        sub->add_option("--modality", o->q.modality, "Modality in the study (CT, MR, …); only its series are listed");
        sub->add_option("--accession", o->q.accessionNumber, "Accession number");
        sub->add_option("--description", o->q.studyDescription, "Study description (wildcards * and ?)");
        sub->add_option("--study", o->q.studyInstanceUid, "Study Instance UID");
        sub->add_option("--max", o->max, "At most this many studies (the query is cancelled beyond)")->check(CLI::Range(1, 1000000));
        sub->add_flag("--show-phi", o->phi, "Show patient name and ID (hidden by default)");
        sub->add_flag("--json", o->json, "Print one JSON object: {\"studies\": [{study_instance_uid, …, \"series\": […]}]}");
        r.add(sub, [o]() -> int {
            parseDateRange(o->date, o->q);
            const Target t = target(o->node);
            const FindResult res = findStudies(t.node, t.settings, o->q, true, o->max);
            if (o->json) {
                nlohmann::json studies = nlohmann::json::array();
                for (const StudyMatch& s : res.studies) {
                    nlohmann::json series = nlohmann::json::array();
                    for (const SeriesMatch& m : s.series)
                        series.push_back({{"series_instance_uid", m.seriesInstanceUid},
                                          {"modality", m.modality},
                                          {"instances", optionalJson(m.instances)},
                                          {"series_number", optionalJson(m.seriesNumber)},
                                          {"series_description", m.seriesDescription}});
                    nlohmann::json j = {{"study_instance_uid", s.studyInstanceUid},
                                        {"study_date", s.studyDate},
                                        {"study_description", s.studyDescription},
                                        {"accession_number", s.accessionNumber},
                                        {"modalities_in_study", s.modalitiesInStudy},
                                        {"instances", optionalJson(s.instances)},
                                        {"series", series}};
                    if (o->phi) {
                        j["patient_id"] = s.patientId;
                        j["patient_name"] = s.patientName;
                    }
                    studies.push_back(std::move(j));
                }
                printJson({{"studies", studies}, {"truncated", res.truncated}});
                return kOk;
            }
            std::cout << res.studies.size() << " studies" << (res.truncated ? " (more matched: --max)" : "") << "\n";
            for (const StudyMatch& s : res.studies) {
                std::cout << s.studyDate << "  " << s.modalitiesInStudy << "  '" << s.studyDescription << "'  accession '"
                          << s.accessionNumber << "'";
                if (o->phi) std::cout << "  patient '" << s.patientName << "' id '" << s.patientId << "'";
                std::cout << "\n  " << s.studyInstanceUid << "\n";
                for (const SeriesMatch& m : s.series)
                    std::cout << "    " << std::left << std::setw(4) << m.modality << std::right << " #" << std::setw(4)
                              << (m.seriesNumber ? std::to_string(*m.seriesNumber) : "") << "  "
                              << (m.instances ? std::to_string(*m.instances) : "?") << " instances  '" << m.seriesDescription
                              << "'\n      " << m.seriesInstanceUid << "\n";
            }
            return kOk;
        });
    }
    addRetrieveCommand(pacs, r, "get", "Retrieve a study or series by C-GET (over the same association; no inbound port); DICOMweb: WADO-RS", false);
    addRetrieveCommand(pacs, r, "move", "Retrieve a study or series by C-MOVE to hdrvr's own C-STORE SCP", true);
    {
        auto* sub = pacs->add_subcommand("send", "Send DICOM files to a node (C-STORE; DICOMweb: STOW-RS)");
        struct Opts {
            NodeOptions node;
            std::vector<std::string> files;
            bool json = false;
        };
        auto o = std::make_shared<Opts>();
        addNodeOptions(sub, o->node);
        sub->add_option("files", o->files, "DICOM files, or folders searched recursively")->required();
        sub->add_flag("--json", o->json, "Print one JSON object: {sent, failed, skipped, failures}");
        r.add(sub, [o]() -> int {
            const Target t = target(o->node);
            const std::vector<fs::path> files(o->files.begin(), o->files.end());
            const SendResult res = sendFiles(t.node, t.settings, files, app::cliProgress());
            app::clearCliProgress();
            if (o->json)
                printJson({{"sent", res.sent}, {"failed", res.failed}, {"skipped", res.skipped}, {"failures", res.failures}});
            else {
                std::cout << res.sent << " instances sent to node '" << t.node.name << "', " << res.failed << " refused, "
                          << res.skipped.size() << " files skipped\n";
                for (const auto& f : res.failures) std::cout << "  refused: " << f << "\n";
                for (const auto& s : res.skipped) std::cout << "  skipped: " << s << "\n";
            }
            if (res.failed > 0)
                throw InputError("node '" + t.node.name + "' refused " + std::to_string(res.failed) + " of " +
                                 std::to_string(res.sent + res.failed) + " instances: " + res.failures.front());
            return kOk;
        });
    }
}

}  // namespace hdrvr::cli
