#pragma once
// A private archive on loopback: Debian's Orthanc started as a child process with a configuration
// of its own in a folder the caller owns (storage and index there too), its DIMSE and HTTP ports
// chosen free on 127.0.0.1, HTTP remote access off. `hdrvr bench pacs` measures retrieval against it
// without touching a site's archive, and the PACS tests start theirs through it
// (tests/support/orthanc_server.h): HTTP authentication, HTTPS and DIMSE over TLS are options. Orthanc 1.10 answers C-FIND/C-GET/C-MOVE only for allowed
// callers, so every caller is allowed, and C-MOVE destinations are listed as modalities. Killed at
// destruction. Nothing here contacts an address other than 127.0.0.1.
#include "dicom/net/pacs_config.h"

#include <sys/types.h>

#include <filesystem>
#include <initializer_list>
#include <optional>
#include <string>
#include <vector>

namespace hdrvr::dicom::net {

// A TCP port on 127.0.0.1 that was free a moment ago (the kernel's pick for port 0), asked again
// while it is one of `avoid`.
int freeLoopbackPort(std::initializer_list<int> avoid = {});

struct MoveDestination {
    std::string name, aeTitle;
    int port = 0;  // on 127.0.0.1
};

// DIMSE over TLS (PS3.15 Annex B): the archive's certificate and key (PEM), and the CA its callers'
// certificates must verify against (a caller without one is refused).
struct PrivateArchiveTls {
    std::filesystem::path certificate, key, trusted;
};

struct PrivateArchiveOptions {
    std::filesystem::path orthanc;          // the executable; empty: Orthanc in /usr/sbin, /usr/bin
    std::string aeTitle = "ORTHANC";
    std::vector<MoveDestination> moveDestinations;
    bool dicomWeb = false;                  // load the DICOMweb plugin, at /dicom-web/
    std::filesystem::path dicomWebPlugin;   // the plugin; empty: Debian's /usr/share/orthanc/plugins
    std::vector<int> avoidPorts;            // ports the caller has handed out already
    std::string user, password;             // HTTP basic authentication with this one registered user
    std::filesystem::path httpsBundle;      // HTTPS with this PEM (certificate, then its key)
    std::optional<PrivateArchiveTls> dicomTls;
};

class PrivateArchive {
public:
    // Writes the configuration into `dir` (created) and starts Orthanc; throws Error naming the
    // executable (or the DICOMweb plugin) when it is missing, or the log file when Orthanc exits or
    // does not answer in 60 s.
    PrivateArchive(std::filesystem::path dir, PrivateArchiveOptions options);
    ~PrivateArchive();
    PrivateArchive(const PrivateArchive&) = delete;
    PrivateArchive& operator=(const PrivateArchive&) = delete;

    // SIGKILL, as a crash would end it; start() again on the same storage.
    void kill();
    void start();

    int dicomPort() const { return dicomPort_; }
    int httpPort() const { return httpPort_; }
    PacsNode dimseNode() const;          // AET@127.0.0.1:dicomPort
    std::string dicomWebUrl() const;     // http(s)://127.0.0.1:httpPort/dicom-web (with dicomWeb)
    const std::filesystem::path& log() const { return log_; }

private:
    std::filesystem::path dir_, log_, config_, executable_;
    PrivateArchiveOptions options_;
    int dicomPort_ = 0, httpPort_ = 0;
    pid_t pid_ = -1;
};

// The Orthanc executable at its Debian place, or an empty path.
std::filesystem::path findOrthanc();

}  // namespace hdrvr::dicom::net
