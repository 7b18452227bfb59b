#include "dicom/net/pacs_config.h"

#include "core/error.h"
#include "core/text_file.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <cstdio>
#include <map>
#include <set>
#include <sys/stat.h>
#include <unistd.h>

namespace hdrvr::dicom::net {
namespace fs = std::filesystem;

namespace {

using nlohmann::json;

std::string octalMode(unsigned mode) {
    char buf[8];
    std::snprintf(buf, sizeof buf, "%04o", mode & 07777u);
    return buf;
}

// The credentials file must be the user's own and closed to group and others: a password that any
// local account can read is no secret (the same rule ssh applies to its keys).
fs::path checkedPrivateFile(const fs::path& file, const std::string& node, const fs::path& config, const char* kind) {
    struct stat st {};
    if (::stat(file.c_str(), &st) != 0)
        throw InputError("PACS configuration " + config.string() + ": node '" + node + "': " + kind + " file " + file.string() +
                         " cannot be read: " + std::strerror(errno));
    if (!S_ISREG(st.st_mode))
        throw InputError("PACS configuration " + config.string() + ": node '" + node + "': " + kind + " file " + file.string() +
                         " is not a regular file");
    if (st.st_uid != ::geteuid())
        throw InputError("PACS configuration " + config.string() + ": node '" + node + "': " + kind + " file " + file.string() +
                         " belongs to uid " + std::to_string(st.st_uid) + ", not to this user (uid " +
                         std::to_string(::geteuid()) + ")");
    if ((st.st_mode & 077u) != 0)
        throw InputError("PACS configuration " + config.string() + ": node '" + node + "': " + kind + " file " + file.string() +
                         " has mode " + octalMode(st.st_mode) +
                         ": it must be readable by its owner only (chmod 600)");
    return file;
}

int checkedPort(const json& v, const std::string& what) {
    if (!v.is_number_integer() || v.get<long long>() < 1 || v.get<long long>() > 65535)
        throw InputError(what + " " + v.dump() + " is not a TCP port in 1..65535");
    return v.get<int>();
}

void checkHost(const std::string& host, const std::string& what) {
    if (host.empty() || host.size() > 253 ||
        !std::all_of(host.begin(), host.end(), [](char c) {
            return std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-' || c == ':' || c == '_';
        }))
        throw InputError(what + " '" + host + "' is not a host name or IP address");
}

void checkUrl(const std::string& url, const std::string& what) {
    const size_t scheme = url.rfind("http://", 0) == 0 ? 7 : url.rfind("https://", 0) == 0 ? 8 : 0;
    if (scheme == 0) throw InputError(what + " '" + url + "' is not an http:// or https:// URL");
    // A password in the URL would be shown wherever the URL is (hdrvr pacs nodes, error messages).
    const std::string authority = url.substr(scheme, url.find('/', scheme) - scheme);
    if (authority.find('@') != std::string::npos)
        throw InputError(what + ": a URL with a user name or password in it is refused: put them in a credentials file");
    if (authority.empty()) throw InputError(what + " '" + url + "' has no host");
}

// The host of an http(s) URL checkUrl accepted, without port or IPv6 brackets, lower-cased.
std::string urlHost(const std::string& url) {
    const size_t scheme = url.find("://");
    if (scheme == std::string::npos) return {};
    std::string authority = url.substr(scheme + 3, url.find('/', scheme + 3) - scheme - 3);
    std::string host;
    if (!authority.empty() && authority.front() == '[')
        host = authority.substr(1, authority.find(']') - 1);
    else
        host = authority.substr(0, authority.find(':'));
    std::transform(host.begin(), host.end(), host.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return host;
}

bool isLoopbackHost(const std::string& host) {
    if (host == "localhost" || host == "::1") return true;
    // 127.0.0.0/8 (RFC 1122 §3.2.1.3), written as a dotted IPv4 address.
    if (host.rfind("127.", 0) != 0) return false;
    int parts = 0;
    for (size_t i = 0; i <= host.size();) {
        const size_t dot = std::min(host.find('.', i), host.size());
        const std::string part = host.substr(i, dot - i);
        if (part.empty() || part.size() > 3 || !std::all_of(part.begin(), part.end(), [](char c) { return c >= '0' && c <= '9'; }) ||
            std::stoi(part) > 255)
            return false;
        ++parts;
        i = dot + 1;
    }
    return parts == 4;
}

std::string stringField(const json& o, const char* key, const std::string& what) {
    const json& v = o.at(key);
    if (!v.is_string()) throw InputError(what + ": '" + key + "' is " + v.dump() + ", expected a string");
    return v.get<std::string>();
}

double timeoutField(const json& v, const std::string& what) {
    if (!v.is_number() || !(v.get<double>() > 0) || v.get<double>() > 86400)
        throw InputError(what + " " + v.dump() + " is not a timeout in seconds in (0, 86400]");
    return v.get<double>();
}

void rejectUnknown(const json& o, const std::set<std::string>& known, const std::string& what) {
    for (const auto& [k, v] : o.items())
        if (!known.count(k)) {
            std::string list;
            for (const auto& n : known) list += (list.empty() ? "" : ", ") + n;
            throw InputError(what + ": unknown field '" + k + "' (known: " + list + ")");
        }
}

PacsNode parseNode(const json& o, const fs::path& file) {
    const std::string where = "PACS configuration " + file.string();
    if (!o.is_object()) throw InputError(where + ": a node is " + o.dump() + ", expected an object");
    if (!o.contains("name")) throw InputError(where + ": a node has no 'name'");
    PacsNode n;
    n.source = file;
    n.name = stringField(o, "name", where);
    const std::string what = where + ": node '" + n.name + "'";
    if (n.name.empty() || n.name.find_first_of("@:/ ") != std::string::npos)
        throw InputError(what + ": a node's name is not empty and has no '@', ':', '/' or space");
    rejectUnknown(o, {"name", "ae_title", "host", "port", "url", "credentials", "tls", "description"}, what);
    const bool dimse = o.contains("ae_title") || o.contains("host") || o.contains("port");
    if (dimse && o.contains("url")) throw InputError(what + ": has both a DICOMweb 'url' and DIMSE 'ae_title'/'host'/'port'");
    if (o.contains("url")) {
        n.url = stringField(o, "url", what);
        checkUrl(n.url, what + ": url");
    } else {
        for (const char* k : {"ae_title", "host", "port"})
            if (!o.contains(k)) throw InputError(what + ": a DIMSE node needs 'ae_title', 'host' and 'port' (missing '" + k + "')");
        n.aeTitle = stringField(o, "ae_title", what);
        checkAeTitle(n.aeTitle, what + ": ae_title");
        n.host = stringField(o, "host", what);
        checkHost(n.host, what + ": host");
        n.port = checkedPort(o.at("port"), what + ": port");
    }
    if (o.contains("credentials")) {
        fs::path c = stringField(o, "credentials", what);
        if (c.is_relative()) c = file.parent_path() / c;
        n.credentials = checkedPrivateFile(c, n.name, file, "credentials");
    }
    if (o.contains("tls")) {
        const json& t = o.at("tls");
        const std::string tw = what + ": tls";
        if (!t.is_object()) throw InputError(tw + " is " + t.dump() + ", expected an object");
        rejectUnknown(t, {"ca_file", "certificate", "private_key"}, tw);
        const auto path = [&](const char* key) {
            if (!t.contains(key)) return fs::path();
            fs::path p = stringField(t, key, tw);
            if (p.is_relative()) p = file.parent_path() / p;
            std::error_code ec;
            if (!fs::is_regular_file(p, ec)) throw InputError(tw + "." + key + ": " + p.string() + " is not a file");
            return p;
        };
        PacsTls tls{path("ca_file"), path("certificate"), path("private_key")};
        if (tls.certificate.empty() != tls.privateKey.empty())
            throw InputError(tw + ": 'certificate' and 'private_key' go together (hdrvr's own certificate and its key)");
        if (!n.isDimse() && !tls.certificate.empty())
            throw InputError(tw + ": a DICOMweb node takes only 'ca_file' (https verifies the server)");
        if (!n.isDimse() && n.url.rfind("https://", 0) != 0)
            throw InputError(tw + ": the url '" + n.url + "' is http://, not https://");
        if (n.isDimse() && tls.caFile.empty())
            throw InputError(tw + ": a DIMSE node over TLS needs 'ca_file', the certificates its archive's is verified against");
        if (!tls.privateKey.empty()) checkedPrivateFile(tls.privateKey, n.name, file, "private key");
        n.tls = std::move(tls);
    }
    return n;
}

}  // namespace

std::string plainHttpCredentialsWarning(const PacsNode& node) {
    if (node.isDimse() || node.credentials.empty() || node.url.rfind("http://", 0) != 0) return {};
    const std::string host = urlHost(node.url);
    if (isLoopbackHost(host)) return {};
    return "node '" + node.name + "' sends its credentials (" + node.credentials.string() + ") to " + host +
           " over plain http: anyone on the network between can read them and the studies; use an https:// URL";
}

void checkAeTitle(const std::string& ae, const std::string& what) {
    const bool printable = std::all_of(ae.begin(), ae.end(), [](char c) { return c >= 0x20 && c < 0x7f && c != '\\'; });
    if (ae.empty() || ae.size() > 16 || !printable || ae.find_first_not_of(' ') == std::string::npos)
        throw InputError(what + " '" + ae + "' is not an AE title (1 to 16 printable characters, no backslash)");
}

PacsConfig loadPacsConfig(const std::vector<fs::path>& files) {
    PacsConfig config;
    std::map<std::string, PacsNode> nodes;
    for (const fs::path& file : files) {
        std::error_code ec;
        if (!fs::exists(file, ec)) continue;
        const std::string where = "PACS configuration " + file.string();
        json j;
        try {
            j = json::parse(readTextInput(file, "PACS configuration"));
        } catch (const json::exception& e) {
            throw InputError(where + ": not JSON: " + e.what());
        }
        if (!j.is_object()) throw InputError(where + ": expected a JSON object");
        rejectUnknown(j, {"ae_title", "scp_port", "timeouts_s", "nodes", "cache"}, where);
        if (j.contains("ae_title")) {
            config.aeTitle = stringField(j, "ae_title", where);
            checkAeTitle(config.aeTitle, where + ": ae_title");
        }
        if (j.contains("scp_port")) config.scpPort = checkedPort(j.at("scp_port"), where + ": scp_port");
        if (j.contains("timeouts_s")) {
            const json& t = j.at("timeouts_s");
            if (!t.is_object()) throw InputError(where + ": 'timeouts_s' is " + t.dump() + ", expected an object");
            rejectUnknown(t, {"connect", "acse", "dimse"}, where + ": timeouts_s");
            if (t.contains("connect")) config.timeouts.connect_s = timeoutField(t.at("connect"), where + ": timeouts_s.connect");
            if (t.contains("acse")) config.timeouts.acse_s = timeoutField(t.at("acse"), where + ": timeouts_s.acse");
            if (t.contains("dimse")) config.timeouts.dimse_s = timeoutField(t.at("dimse"), where + ": timeouts_s.dimse");
        }
        if (j.contains("cache")) {
            const json& c = j.at("cache");
            if (!c.is_object()) throw InputError(where + ": 'cache' is " + c.dump() + ", expected an object");
            rejectUnknown(c, {"folder", "max_gib"}, where + ": cache");
            if (c.contains("folder")) {
                fs::path f = stringField(c, "folder", where + ": cache");
                if (f.empty()) throw InputError(where + ": cache.folder is empty; expected a folder");
                config.cache.folder = f.is_relative() ? file.parent_path() / f : f;
            }
            if (c.contains("max_gib")) {
                const json& v = c.at("max_gib");
                if (!v.is_number() || !(v.get<double>() > 0) || v.get<double>() > 1e6)
                    throw InputError(where + ": cache.max_gib " + v.dump() + " is not a size in GiB in (0, 1e6]");
                config.cache.maxGib = v.get<double>();
            }
        }
        if (j.contains("nodes")) {
            const json& list = j.at("nodes");
            if (!list.is_array()) throw InputError(where + ": 'nodes' is " + list.dump() + ", expected an array");
            std::set<std::string> here;
            for (const json& o : list) {
                PacsNode n = parseNode(o, file);
                if (!here.insert(n.name).second) throw InputError(where + ": node '" + n.name + "' is defined twice");
                nodes[n.name] = std::move(n);  // a later file shadows an earlier one
            }
        }
        config.files.push_back(file);
    }
    for (auto& [name, n] : nodes) config.nodes.push_back(std::move(n));
    return config;
}

PacsNode resolveNode(const PacsConfig& config, const std::string& spec) {
    for (const PacsNode& n : config.nodes)
        if (n.name == spec) return n;
    PacsNode n;
    n.name = spec;
    if (spec.rfind("http://", 0) == 0 || spec.rfind("https://", 0) == 0) {
        checkUrl(spec, "node");
        n.url = spec;
        return n;
    }
    const size_t at = spec.find('@'), colon = spec.rfind(':');
    if (at != std::string::npos && colon != std::string::npos && colon > at) {
        n.aeTitle = spec.substr(0, at);
        checkAeTitle(n.aeTitle, "node '" + spec + "': AE title");
        n.host = spec.substr(at + 1, colon - at - 1);
        checkHost(n.host, "node '" + spec + "': host");
        const std::string portText = spec.substr(colon + 1);
        int port = 0;
        const auto r = std::from_chars(portText.data(), portText.data() + portText.size(), port);
        if (r.ec != std::errc{} || r.ptr != portText.data() + portText.size() || port < 1 || port > 65535)
            throw InputError("node '" + spec + "': port '" + portText + "' is not a TCP port in 1..65535");
        n.port = port;
        return n;
    }
    std::string list;
    for (const PacsNode& c : config.nodes) list += (list.empty() ? "" : ", ") + c.name;
    throw InputError("node '" + spec + "' is neither a configured node (" + (list.empty() ? "none configured" : list) +
                     ") nor AET@HOST:PORT nor an http(s):// URL");
}

}  // namespace hdrvr::dicom::net
