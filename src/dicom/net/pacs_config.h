#pragma once
// The site's PACS configuration: the archive nodes hdrvr may query, retrieve from and send to, its
// own AE title and C-STORE SCP port, and the network timeouts. Read from JSON files (pacs.json) in
// priority order: a later file's settings and nodes shadow an earlier one's (the user's
// ~/.config/hdrvr/pacs.json over the site's /etc/hdrvr/pacs.json). Standard library and
// nlohmann-json only: no network here.
//
//   {
//     "ae_title": "HDRVR",            hdrvr's own AE title (calling AE, C-MOVE destination)
//     "scp_port": 11112,              where its C-STORE SCP listens during a C-MOVE
//     "timeouts_s": {"connect": 10, "acse": 30, "dimse": 60},
//     "cache": {"folder": "/data/hdrvr-studies", "max_gib": 20},   the viewer's study cache
//     "nodes": [
//       {"name": "archive", "ae_title": "ORTHANC", "host": "pacs.example.org", "port": 4242},
//       {"name": "web", "url": "https://pacs.example.org/dicom-web", "credentials": "web.credentials",
//        "tls": {"ca_file": "site-ca.pem"}},
//       {"name": "secure", "ae_title": "ORTHANC", "host": "pacs.example.org", "port": 2762,
//        "tls": {"ca_file": "site-ca.pem", "certificate": "hdrvr.pem", "private_key": "hdrvr.key"}}
//     ]
//   }
//
// Credentials are never inline: "credentials" names a file (relative to the configuration file's
// folder) that must belong to the user and be readable by nobody else (mode 0600 or stricter);
// anything else is refused, naming the file and its mode. For a DICOMweb node the file holds one
// line, either "USER:PASSWORD" (HTTP basic authentication, RFC 7617) or "Bearer TOKEN" (RFC 6750).
//
// "tls": on a DIMSE node, the association runs over TLS (DICOM PS3.15 Annex B), the archive's
// certificate verified against "ca_file"; "certificate" and "private_key" (PEM) are hdrvr's own,
// for an archive that asks for one. On a DICOMweb node only "ca_file" applies: https always
// verifies the server's certificate and host name, against the system's CA store or, when given,
// "ca_file" (a site CA). Paths are relative to the configuration file's folder; the private key
// must be the user's own and closed to others, as a credentials file. There is no way to turn
// verification off.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace hdrvr::dicom::net {

struct PacsTls {
    std::filesystem::path caFile;       // PEM certificates to verify the peer with; empty: the system's store
    std::filesystem::path certificate;  // hdrvr's own certificate (PEM); empty: none offered
    std::filesystem::path privateKey;   // its key (PEM), mode 0600 or stricter
};

struct PacsNode {
    std::string name;     // how the user names it ("archive"); for an inline node, the text given
    std::string aeTitle;  // DIMSE: the called AE title (1..16 characters of the default repertoire)
    std::string host;
    int port = 0;         // 1..65535 for a DIMSE node, 0 for a DICOMweb one
    std::string url;      // DICOMweb base URL (http:// or https://); empty for a DIMSE node
    std::filesystem::path credentials;  // absolute; empty when the node needs none
    std::filesystem::path source;       // the configuration file it came from; empty when inline
    std::optional<PacsTls> tls;         // DIMSE: the association runs over TLS; DICOMweb: a site CA for https

    bool isDimse() const { return url.empty(); }
};

struct PacsTimeouts {
    double connect_s = 10;  // TCP connect
    double acse_s = 30;     // association negotiation and release
    double dimse_s = 60;    // each DIMSE message (a slow archive fails after this long without a word)
};

// Where the viewer keeps retrieved studies (dicom/net/study_cache.h) and how large it may grow.
struct StudyCacheSettings {
    std::filesystem::path folder;  // empty: defaultStudyCacheFolder(); relative: to the configuration file's folder
    double maxGib = 10;            // GiB (2^30 bytes), > 0
};

struct PacsConfig {
    std::string aeTitle = "HDRVR";
    int scpPort = 11112;
    PacsTimeouts timeouts;
    StudyCacheSettings cache;
    std::vector<PacsNode> nodes;                 // sorted by name, each name once
    std::vector<std::filesystem::path> files;   // the configuration files that were read
};

// Reads the files that exist of `files` (lowest priority first) into one configuration. Throws
// InputError naming the file for JSON that does not parse, an unknown or mistyped field, a bad
// AE title, host, port or URL, a node both DIMSE and DICOMweb, or a credentials file that is
// missing, not the user's, or readable by group or others.
PacsConfig loadPacsConfig(const std::vector<std::filesystem::path>& files);

// The node `spec` names: a configured node's name first, then inline `AET@HOST:PORT` or an http(s)
// URL. Throws InputError for anything else, listing the configured names.
PacsNode resolveNode(const PacsConfig& config, const std::string& spec);

// A warning for a node whose credentials would cross the network readable by anyone on the way:
// a DICOMweb node with a credentials file and an http:// URL whose host is not the loopback
// (localhost, 127.0.0.0/8, ::1). hdrvr still uses it, as the site configured it; the CLI and the
// viewer show the warning. Empty when there is nothing to warn of.
std::string plainHttpCredentialsWarning(const PacsNode& node);

// Checks an AE title (1..16 characters, no backslash or control character, not only spaces; PS3.5
// §6.2, VR AE); throws InputError naming `what` and the value.
void checkAeTitle(const std::string& aeTitle, const std::string& what);

}  // namespace hdrvr::dicom::net
