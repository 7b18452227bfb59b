#include "dicom/net/private_archive.h"

#include "core/error.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <thread>

namespace hdrvr::dicom::net {

namespace fs = std::filesystem;

namespace {

sockaddr_in loopback(int port) {
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    a.sin_port = htons(static_cast<uint16_t>(port));
    return a;
}

// Whether 127.0.0.1:port answers an HTTP GET of `path` with `code`: Orthanc is up once /system does.
bool httpAnswers(int port, const char* path, int code) {
    const int s = ::socket(AF_INET, SOCK_STREAM, 0);
    if (s < 0) return false;
    sockaddr_in a = loopback(port);
    bool ok = false;
    if (::connect(s, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0) {
        const std::string req = std::string("GET ") + path + " HTTP/1.0\r\nHost: 127.0.0.1\r\n\r\n";
        if (::send(s, req.data(), req.size(), MSG_NOSIGNAL) == static_cast<ssize_t>(req.size())) {
            char head[12] = {};
            size_t got = 0;
            ssize_t n;
            while (got < sizeof head && (n = ::recv(s, head + got, sizeof head - got, 0)) > 0) got += static_cast<size_t>(n);
            ok = got == sizeof head && std::string(head, 5) == "HTTP/" && std::string(head + 9, 3) == std::to_string(code);
        }
    }
    ::close(s);
    return ok;
}

bool portListening(int port) {
    const int s = ::socket(AF_INET, SOCK_STREAM, 0);
    if (s < 0) return false;
    sockaddr_in a = loopback(port);
    const bool ok = ::connect(s, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0;
    ::close(s);
    return ok;
}

std::string jsonString(const std::string& s) {
    std::string q = "\"";
    for (char c : s) q += (c == '"' || c == '\\') ? std::string("\\") + c : std::string(1, c);
    return q + "\"";
}

}  // namespace

int freeLoopbackPort(std::initializer_list<int> avoid) {
    for (;;) {
        const int s = ::socket(AF_INET, SOCK_STREAM, 0);
        sockaddr_in a = loopback(0);
        socklen_t len = sizeof a;
        if (s < 0 || ::bind(s, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 ||
            ::getsockname(s, reinterpret_cast<sockaddr*>(&a), &len) != 0) {
            if (s >= 0) ::close(s);
            throw NetworkError("cannot bind a socket on 127.0.0.1 to find a free port");
        }
        ::close(s);
        const int port = ntohs(a.sin_port);
        if (std::find(avoid.begin(), avoid.end(), port) == avoid.end()) return port;
    }
}

fs::path findOrthanc() {
    for (const char* p : {"/usr/sbin/Orthanc", "/usr/bin/Orthanc"})
        if (::access(p, X_OK) == 0) return p;
    return {};
}

PrivateArchive::PrivateArchive(fs::path dir, PrivateArchiveOptions options)
    : dir_(std::move(dir)), options_(std::move(options)) {
    executable_ = options_.orthanc.empty() ? findOrthanc() : options_.orthanc;
    if (executable_.empty() || ::access(executable_.c_str(), X_OK) != 0)
        throw InputError("Orthanc executable '" + (executable_.empty() ? std::string("/usr/sbin/Orthanc") : executable_.string()) +
                         "' not found: install Debian's 'orthanc' package");
    const auto avoided = [this](int port) {
        return std::find(options_.avoidPorts.begin(), options_.avoidPorts.end(), port) != options_.avoidPorts.end();
    };
    for (const auto& m : options_.moveDestinations) options_.avoidPorts.push_back(m.port);
    do dicomPort_ = freeLoopbackPort(); while (avoided(dicomPort_));
    do httpPort_ = freeLoopbackPort({dicomPort_}); while (avoided(httpPort_));

    fs::create_directories(dir_ / "storage");
    fs::create_directories(dir_ / "index");
    log_ = dir_ / "orthanc.log";
    config_ = dir_ / "orthanc.json";
    const fs::path plugin = options_.dicomWebPlugin.empty() ? fs::path("/usr/share/orthanc/plugins/libOrthancDicomWeb.so") : options_.dicomWebPlugin;
    if (options_.dicomWeb && ::access(plugin.c_str(), R_OK) != 0)
        throw InputError("Orthanc's DICOMweb plugin '" + plugin.string() + "' not found: install Debian's 'orthanc-dicomweb' package");
    std::string extra;
    if (!options_.user.empty())
        extra += "  \"RegisteredUsers\": {" + jsonString(options_.user) + ": " + jsonString(options_.password) + "},\n";
    if (!options_.httpsBundle.empty()) extra += "  \"SslCertificate\": " + jsonString(options_.httpsBundle.string()) + ",\n";
    if (options_.dicomTls)
        extra += "  \"DicomTlsEnabled\": true, \"DicomTlsCertificate\": " + jsonString(options_.dicomTls->certificate.string()) +
                 ", \"DicomTlsPrivateKey\": " + jsonString(options_.dicomTls->key.string()) +
                 ",\n  \"DicomTlsTrustedCertificates\": " + jsonString(options_.dicomTls->trusted.string()) +
                 ", \"DicomTlsRemoteCertificateRequired\": true,\n";
    std::string modalities;
    for (const auto& m : options_.moveDestinations)
        modalities += (modalities.empty() ? "" : ", ") + jsonString(m.name) + ": [" + jsonString(m.aeTitle) + ", \"127.0.0.1\", " +
                      std::to_string(m.port) + "]";
    std::ofstream out(config_);
    out << "{\n"
        << extra
        << "  \"Name\": \"hdrvr-private\",\n"
        << "  \"StorageDirectory\": " << jsonString((dir_ / "storage").string()) << ",\n"
        << "  \"IndexDirectory\": " << jsonString((dir_ / "index").string()) << ",\n"
        << "  \"DicomServerEnabled\": true,\n"
        << "  \"DicomAet\": " << jsonString(options_.aeTitle) << ",\n"
        << "  \"DicomPort\": " << dicomPort_ << ",\n"
        << "  \"DicomCheckCalledAet\": true,\n"
        << "  \"DicomAlwaysAllowEcho\": true, \"DicomAlwaysAllowStore\": true, \"DicomAlwaysAllowFind\": true,\n"
        << "  \"DicomAlwaysAllowGet\": true, \"DicomAlwaysAllowMove\": true,\n"
        << "  \"DicomModalities\": {" << modalities << "},\n"
        << "  \"DicomAssociationCloseDelay\": 0,\n"
        << "  \"HttpServerEnabled\": true,\n"
        << "  \"HttpPort\": " << httpPort_ << ",\n"
        << "  \"RemoteAccessAllowed\": false, \"AuthenticationEnabled\": " << (options_.user.empty() ? "false" : "true")
        << ", \"SslEnabled\": " << (options_.httpsBundle.empty() ? "false" : "true") << ",\n"
        << "  \"Plugins\": [" << (options_.dicomWeb ? jsonString(plugin.string()) : "") << "],\n"
        << "  \"DicomWeb\": {\"Enable\": " << (options_.dicomWeb ? "true" : "false") << ", \"Root\": \"/dicom-web/\", \"EnableWado\": false},\n"
        << "  \"SaveJobs\": false, \"StorageCompression\": false, \"OverwriteInstances\": false\n"
        << "}\n";
    out.close();
    if (!out) throw OutputError("cannot write the private archive's configuration '" + config_.string() + "'");
    start();
}

PrivateArchive::~PrivateArchive() { kill(); }

void PrivateArchive::start() {
    if (pid_ > 0) return;
    pid_ = ::fork();
    if (pid_ < 0) throw Error("cannot start '" + executable_.string() + "' (fork failed)");
    if (pid_ == 0) {
        if (FILE* f = std::freopen(log_.c_str(), "a", stdout)) (void)f;
        ::dup2(STDOUT_FILENO, STDERR_FILENO);
        ::execl(executable_.c_str(), "Orthanc", config_.c_str(), static_cast<char*>(nullptr));
        ::_exit(127);
    }
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (std::chrono::steady_clock::now() < deadline) {
        int status = 0;
        if (::waitpid(pid_, &status, WNOHANG) == pid_) {
            pid_ = -1;
            throw Error("Orthanc exited at start; see '" + log_.string() + "'");
        }
        // With authentication the GET is answered 401; over HTTPS a listening port is all it shows.
        if (httpAnswers(httpPort_, "/system", options_.user.empty() ? 200 : 401) || (!options_.httpsBundle.empty() && portListening(httpPort_)))
            return;
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    kill();
    throw NetworkError("Orthanc did not answer on 127.0.0.1:" + std::to_string(httpPort_) + " within 60 s; see '" + log_.string() + "'");
}

void PrivateArchive::kill() {
    if (pid_ <= 0) return;
    ::kill(pid_, SIGKILL);
    ::waitpid(pid_, nullptr, 0);
    pid_ = -1;
}

PacsNode PrivateArchive::dimseNode() const {
    PacsNode n;
    n.aeTitle = options_.aeTitle;
    n.host = "127.0.0.1";
    n.port = dicomPort_;
    n.name = n.aeTitle + "@127.0.0.1:" + std::to_string(dicomPort_);
    return n;
}

std::string PrivateArchive::dicomWebUrl() const {
    return std::string(options_.httpsBundle.empty() ? "http" : "https") + "://127.0.0.1:" + std::to_string(httpPort_) + "/dicom-web";
}

}  // namespace hdrvr::dicom::net
