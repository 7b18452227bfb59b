#include "dicom/net/dicomweb_client.h"

#include "core/error.h"
#include "core/output_set.h"
#include "core/text_file.h"
#include "dicom/dcmtk_io.h"
#include "dicom/net/instance_folder.h"

#include <curl/curl.h>
#include <dcmtk/config/osconfig.h>
#include <dcmtk/dcmdata/dcdeftag.h>
#include <dcmtk/dcmdata/dcfilefo.h>
#include <dcmtk/dcmdata/dcmetinf.h>
#include <dcmtk/dcmdata/dcxfer.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <pthread.h>
#include <random>
#include <signal.h>
#include <set>

namespace hdrvr::dicom::net::dicomweb {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string describe(const PacsNode& n) { return "node '" + n.name + "'" + (n.name == n.url ? "" : " (" + n.url + ")"); }

long seconds(double s) { return static_cast<long>(std::max(1.0, std::ceil(s))); }

std::string baseUrl(const PacsNode& node) {
    if (node.isDimse()) throw InputError(describe(node) + " is a DIMSE node; this needs a DICOMweb node (an http(s):// URL)");
    std::string u = node.url;
    while (!u.empty() && u.back() == '/') u.pop_back();
    return u;
}

// The credentials file: "USER:PASSWORD" (HTTP basic, RFC 7617) or "Bearer TOKEN" (RFC 6750), one
// line. Read at each call, so a changed password needs no restart. Its content is never shown.
struct Credentials {
    std::string user, password, bearer;
};

std::optional<Credentials> readCredentials(const PacsNode& node) {
    if (node.credentials.empty()) return std::nullopt;
    std::string t = readTextInput(node.credentials, "credentials file");
    while (!t.empty() && (t.back() == '\n' || t.back() == '\r' || t.back() == ' ')) t.pop_back();
    Credentials c;
    if (t.rfind("Bearer ", 0) == 0) {
        c.bearer = t.substr(7);
        if (!c.bearer.empty() && c.bearer.find_first_of("\r\n") == std::string::npos) return c;
    } else if (const size_t colon = t.find(':'); colon != std::string::npos && colon > 0 && t.find('\n') == std::string::npos) {
        c.user = t.substr(0, colon);
        c.password = t.substr(colon + 1);
        return c;
    }
    throw InputError(describe(node) + ": credentials file " + node.credentials.string() +
                     " holds neither one line USER:PASSWORD (HTTP basic) nor one line 'Bearer TOKEN'");
}

// One HTTP exchange. The body of a 2xx answer goes to `onBody` as it arrives; anything else is kept
// (its first 64 KiB) for the error message.
struct Request {
    std::string method = "GET", url, accept;
    std::vector<std::string> headers;
    std::function<size_t(char*, size_t)> readBody;  // POST: fills the buffer, returns bytes (0: end)
    curl_off_t bodySize = -1;
    std::function<void(std::string_view, const std::string& contentType)> onBody;
    std::string what;  // "QIDO-RS search", … for messages
    long alsoOk = 0;   // a non-2xx status whose body is read as an answer (STOW-RS 409)
};

struct Response {
    long status = 0;
    std::string contentType, errorBody;
};

void globalInit() {
    static std::once_flag once;
    std::call_once(once, [] { curl_global_init(CURL_GLOBAL_DEFAULT); });
}

// What libcurl's callbacks see of the exchange under way. An exception in a callback cannot cross
// libcurl's C frames: it is kept and thrown again once curl_easy_perform returns.
struct Exchange {
    Request* r;
    Response* resp;
    std::exception_ptr* failure;
    CURL* curl;
};

size_t readCallback(char* buf, size_t size, size_t n, void* p) {
    auto* c = static_cast<Exchange*>(p);
    try {
        return c->r->readBody(buf, size * n);
    } catch (...) {
        *c->failure = std::current_exception();
        return CURL_READFUNC_ABORT;
    }
}

size_t headerCallback(char* buf, size_t size, size_t n, void* p) {
    auto* c = static_cast<Exchange*>(p);
    const std::string line(buf, size * n);
    if (line.rfind("HTTP/", 0) == 0) c->resp->contentType.clear();  // a new answer (after a 100 or 401)
    const size_t colon = line.find(':');
    if (colon != std::string::npos) {
        std::string name = line.substr(0, colon);
        std::transform(name.begin(), name.end(), name.begin(), [](unsigned char ch) { return static_cast<char>(std::tolower(ch)); });
        if (name == "content-type") {
            std::string v = line.substr(colon + 1);
            const size_t b = v.find_first_not_of(" \t"), e = v.find_last_not_of(" \t\r\n");
            c->resp->contentType = b == std::string::npos ? "" : v.substr(b, e - b + 1);
        }
    }
    return size * n;
}

size_t writeCallback(char* buf, size_t size, size_t n, void* p) {
    auto* c = static_cast<Exchange*>(p);
    const size_t bytes = size * n;
    if (c->resp->status == 0) curl_easy_getinfo(c->curl, CURLINFO_RESPONSE_CODE, &c->resp->status);
    if ((c->resp->status < 200 || c->resp->status >= 300) && c->resp->status != c->r->alsoOk) {
        if (c->resp->errorBody.size() < 65536) c->resp->errorBody.append(buf, std::min<size_t>(bytes, 65536));
        return bytes;
    }
    try {
        if (c->r->onBody) c->r->onBody(std::string_view(buf, bytes), c->resp->contentType);
        return bytes;
    } catch (...) {
        *c->failure = std::current_exception();
        return 0;  // libcurl ends the transfer with CURLE_WRITE_ERROR
    }
}

// SIGPIPE blocked for the calling thread while it lives, and one raised meanwhile discarded: a
// server that hangs up while libcurl (or OpenSSL under it) writes would otherwise end the process.
// libcurl's own guard is off with CURLOPT_NOSIGNAL, and would change the whole process's handler.
class SigpipeBlocked {
public:
    SigpipeBlocked() {
        sigemptyset(&pipe_);
        sigaddset(&pipe_, SIGPIPE);
        pthread_sigmask(SIG_BLOCK, &pipe_, &old_);
    }
    ~SigpipeBlocked() {
        const timespec zero{0, 0};
        while (sigtimedwait(&pipe_, nullptr, &zero) > 0) {
        }
        pthread_sigmask(SIG_SETMASK, &old_, nullptr);
    }
    SigpipeBlocked(const SigpipeBlocked&) = delete;
    SigpipeBlocked& operator=(const SigpipeBlocked&) = delete;

private:
    sigset_t pipe_, old_;
};

class Http {
public:
    Http(const PacsNode& node, const PacsTimeouts& t) : node_(node), timeouts_(t), credentials_(readCredentials(node)) {
        globalInit();
        curl_ = curl_easy_init();
        if (!curl_) throw Error("libcurl: cannot make a handle");
    }
    ~Http() { curl_easy_cleanup(curl_); }
    Http(const Http&) = delete;
    Http& operator=(const Http&) = delete;

    Response perform(Request& r) {
        curl_easy_reset(curl_);
        Response resp;
        std::exception_ptr failure;
        Exchange ctx{&r, &resp, &failure, curl_};
        char errbuf[CURL_ERROR_SIZE] = {0};
        curl_easy_setopt(curl_, CURLOPT_URL, r.url.c_str());
        curl_easy_setopt(curl_, CURLOPT_ERRORBUFFER, errbuf);
        curl_easy_setopt(curl_, CURLOPT_NOSIGNAL, 1L);
        curl_easy_setopt(curl_, CURLOPT_PROTOCOLS_STR, "http,https");
        curl_easy_setopt(curl_, CURLOPT_FOLLOWLOCATION, 0L);  // a redirect could carry the credentials elsewhere
        // https: the server's certificate and its host name, always (no option turns this off).
        curl_easy_setopt(curl_, CURLOPT_SSL_VERIFYPEER, 1L);
        curl_easy_setopt(curl_, CURLOPT_SSL_VERIFYHOST, 2L);
        if (node_.tls && !node_.tls->caFile.empty()) curl_easy_setopt(curl_, CURLOPT_CAINFO, node_.tls->caFile.c_str());
        curl_easy_setopt(curl_, CURLOPT_CONNECTTIMEOUT_MS, static_cast<long>(std::ceil(timeouts_.connect_s * 1000)));
        // A stall: less than one byte a second for timeouts.dimse_s seconds, the DIMSE timeout's meaning.
        curl_easy_setopt(curl_, CURLOPT_LOW_SPEED_LIMIT, 1L);
        curl_easy_setopt(curl_, CURLOPT_LOW_SPEED_TIME, seconds(timeouts_.dimse_s));
        // libcurl's 16 KiB receive buffer made a retrieve of 512 MiB some 33 000 reads, each handed
        // on as one write to its instance's file; 512 KiB lets a read take what the socket holds.
        curl_easy_setopt(curl_, CURLOPT_BUFFERSIZE, 512L * 1024);
        curl_slist* headers = nullptr;
        if (!r.accept.empty()) headers = curl_slist_append(headers, ("Accept: " + r.accept).c_str());
        for (const auto& h : r.headers) headers = curl_slist_append(headers, h.c_str());
        if (credentials_ && !credentials_->bearer.empty())
            headers = curl_slist_append(headers, ("Authorization: Bearer " + credentials_->bearer).c_str());
        if (credentials_ && credentials_->bearer.empty()) {
            curl_easy_setopt(curl_, CURLOPT_HTTPAUTH, static_cast<long>(CURLAUTH_BASIC));
            curl_easy_setopt(curl_, CURLOPT_USERNAME, credentials_->user.c_str());
            curl_easy_setopt(curl_, CURLOPT_PASSWORD, credentials_->password.c_str());
        }
        if (r.method == "POST") {
            headers = curl_slist_append(headers, "Expect:");  // no 100-continue round trip
            curl_easy_setopt(curl_, CURLOPT_POST, 1L);
            curl_easy_setopt(curl_, CURLOPT_POSTFIELDSIZE_LARGE, r.bodySize);
            curl_easy_setopt(curl_, CURLOPT_READDATA, &ctx);
            curl_easy_setopt(curl_, CURLOPT_READFUNCTION, &readCallback);
        }
        curl_easy_setopt(curl_, CURLOPT_HTTPHEADER, headers);
        curl_easy_setopt(curl_, CURLOPT_HEADERDATA, &ctx);
        curl_easy_setopt(curl_, CURLOPT_HEADERFUNCTION, &headerCallback);
        curl_easy_setopt(curl_, CURLOPT_WRITEDATA, &ctx);
        curl_easy_setopt(curl_, CURLOPT_WRITEFUNCTION, &writeCallback);
        CURLcode code;
        {
            const SigpipeBlocked guard;
            code = curl_easy_perform(curl_);
        }
        curl_slist_free_all(headers);
        curl_easy_getinfo(curl_, CURLINFO_RESPONSE_CODE, &resp.status);
        if (failure) std::rethrow_exception(failure);
        if (code != CURLE_OK) failTransfer(r, code, errbuf);
        checkStatus(r, resp);
        return resp;
    }

    const PacsNode& node() const { return node_; }

private:
    [[noreturn]] void failTransfer(const Request& r, CURLcode code, const char* errbuf) const {
        const std::string why = errbuf[0] ? std::string(errbuf) : std::string(curl_easy_strerror(code));
        const std::string who = describe(node_) + ": " + r.what;
        switch (code) {
        case CURLE_PEER_FAILED_VERIFICATION:
        case CURLE_SSL_CACERT_BADFILE:
        case CURLE_SSL_CERTPROBLEM:
        case CURLE_SSL_ISSUER_ERROR:
            throw InputError(who + ": the server's certificate does not verify against " +
                             (node_.tls && !node_.tls->caFile.empty() ? "tls.ca_file " + node_.tls->caFile.string()
                                                                       : std::string("the system's CA store")) +
                             ": " + why);
        case CURLE_OPERATION_TIMEDOUT:
            throw NetworkError(who + ": no answer in time (timeouts_s: connect " + std::to_string(seconds(timeouts_.connect_s)) +
                               " s, a stalled transfer " + std::to_string(seconds(timeouts_.dimse_s)) + " s): " + why);
        case CURLE_COULDNT_CONNECT:
        case CURLE_COULDNT_RESOLVE_HOST:
            throw NetworkError(who + ": cannot connect: " + why);
        case CURLE_PARTIAL_FILE:
        case CURLE_RECV_ERROR:
        case CURLE_SEND_ERROR:
        case CURLE_GOT_NOTHING:
            throw NetworkError(who + ": the connection was lost mid-answer: " + why);
        default:
            throw NetworkError(who + ": " + why);
        }
    }

    void checkStatus(const Request& r, const Response& resp) const {
        const long s = resp.status;
        if ((s >= 200 && s < 300) || s == r.alsoOk) return;
        const std::string who = describe(node_) + ": " + r.what + ": HTTP " + std::to_string(s);
        // Only a short, printable extract of what the archive said: it is a diagnostic, not data.
        std::string said = resp.errorBody.substr(0, 200);
        std::replace_if(said.begin(), said.end(), [](unsigned char c) { return c < 0x20 || c >= 0x7f; }, ' ');
        const std::string tail = said.find_first_not_of(' ') == std::string::npos ? "" : " (the archive said: " + said + ")";
        if (s == 401 || s == 403)
            throw InputError(who + ": authentication failed: " +
                             (node_.credentials.empty() ? std::string("the node has no credentials file")
                                                        : "check the credentials file " + node_.credentials.string()));
        if (s == 404) throw InputError(who + ": not found (no such study or series on the archive, or a wrong base URL)" + tail);
        if (s >= 500) throw NetworkError(who + ": the archive failed" + tail);
        throw InputError(who + ": refused" + tail);
    }

    PacsNode node_;
    PacsTimeouts timeouts_;
    std::optional<Credentials> credentials_;
    CURL* curl_ = nullptr;
};

std::string escape(const std::string& v) {
    std::string out;
    static const char* hex = "0123456789ABCDEF";
    for (unsigned char c : v) {
        if (std::isalnum(c) || c == '-' || c == '.' || c == '_' || c == '~' || c == '*' || c == '?')
            out += static_cast<char>(c);
        else {
            out += '%';
            out += hex[c >> 4];
            out += hex[c & 15];
        }
    }
    return out;
}

// The value of attribute `tag` (8 hex digits) in a DICOM JSON object (PS3.18 Annex F): strings
// joined by backslash, person names by their alphabetic form, numbers as written.
std::string value(const json& o, const char* tag) {
    const auto it = o.find(tag);
    if (it == o.end() || !it->is_object()) return {};
    const auto v = it->find("Value");
    if (v == it->end() || !v->is_array()) return {};
    std::string out;
    for (const json& e : *v) {
        std::string s;
        if (e.is_string())
            s = e.get<std::string>();
        else if (e.is_number_integer())
            s = std::to_string(e.get<long long>());
        else if (e.is_number())
            s = e.dump();
        else if (e.is_object() && e.contains("Alphabetic") && e.at("Alphabetic").is_string())
            s = e.at("Alphabetic").get<std::string>();
        out += (out.empty() ? "" : "\\") + s;
    }
    return out;
}

std::optional<int> count(const json& o, const char* tag) {
    const std::string t = value(o, tag);
    if (t.empty()) return std::nullopt;
    try {
        size_t used = 0;
        const long v = std::stol(t, &used);
        if (used != t.size() || v < 0 || v > 1'000'000'000) return std::nullopt;
        return static_cast<int>(v);
    } catch (const std::exception&) {
        return std::nullopt;
    }
}

constexpr const char* kJson = "application/dicom+json";

// A QIDO-RS search: the objects of `path?params`, paged with limit/offset, at most `max` (the
// answer's array is parsed page by page, so memory stays bounded by max and one page).
std::vector<json> qido(Http& http, const std::string& path, const std::string& params, size_t max, bool& truncated,
                       const std::string& what) {
    constexpr size_t kPage = 500;
    std::vector<json> out;
    truncated = false;
    for (size_t offset = 0;;) {
        const size_t limit = std::min(kPage, max + 1 - out.size());
        std::string body;
        Request r;
        r.url = baseUrl(http.node()) + path + "?" + params + (params.empty() ? "" : "&") + "limit=" + std::to_string(limit) +
                "&offset=" + std::to_string(offset);
        r.accept = kJson;
        r.what = what;
        r.onBody = [&](std::string_view b, const std::string&) {
            if (body.size() + b.size() > (std::size_t(256) << 20))
                throw NetworkError(describe(http.node()) + ": " + what + ": an answer of over 256 MiB for one page");
            body.append(b);
        };
        http.perform(r);
        json page = json::array();
        if (body.find_first_not_of(" \r\n\t") != std::string::npos) {  // 204 No Content: no match
            try {
                page = json::parse(body);
            } catch (const json::exception& e) {
                throw NetworkError(describe(http.node()) + ": " + what + ": the answer is not DICOM JSON: " + e.what());
            }
        }
        if (!page.is_array()) throw NetworkError(describe(http.node()) + ": " + what + ": the answer is not a JSON array");
        for (json& o : page) {
            if (out.size() == max) {
                truncated = true;
                return out;
            }
            if (o.is_object()) out.push_back(std::move(o));
        }
        if (page.size() < limit) return out;
        offset += page.size();
    }
}

std::vector<SeriesMatch> findSeries(Http& http, const std::string& studyUid, const std::string& modality) {
    std::string params = "includefield=0008103E&includefield=00200011&includefield=00201209";
    if (!modality.empty()) params += "&Modality=" + escape(modality);
    bool truncated = false;
    std::vector<SeriesMatch> out;
    for (const json& o : qido(http, "/studies/" + studyUid + "/series", params, 100000, truncated, "QIDO-RS series search")) {
        SeriesMatch m;
        m.seriesInstanceUid = value(o, "0020000E");
        m.modality = value(o, "00080060");
        m.seriesDescription = value(o, "0008103E");
        m.seriesNumber = count(o, "00200011");
        m.instances = count(o, "00201209");
        if (!m.seriesInstanceUid.empty()) out.push_back(std::move(m));
    }
    sortSeries(out);
    return out;
}

std::vector<std::string> findInstances(Http& http, const std::string& studyUid, const std::string& seriesUid) {
    bool truncated = false;
    std::vector<std::string> out;
    for (const json& o : qido(http, "/studies/" + studyUid + "/series/" + seriesUid + "/instances", "", 1'000'000, truncated,
                              "QIDO-RS instance search")) {
        std::string uid = value(o, "00080018");
        if (!isUid(uid))
            throw InputError(describe(http.node()) + ": the archive listed an instance whose SOP Instance UID '" + uid + "' is not a UID");
        out.push_back(std::move(uid));
    }
    return out;
}

// The parameter `name` of a Content-Type value (RFC 2045 §5.1; quoted or not), lower-cased name.
std::string contentTypeParameter(const std::string& contentType, const std::string& name) {
    size_t pos = contentType.find(';');
    while (pos != std::string::npos) {
        size_t b = contentType.find_first_not_of(" \t", pos + 1);
        if (b == std::string::npos) break;
        const size_t eq = contentType.find('=', b);
        if (eq == std::string::npos) break;
        std::string key = contentType.substr(b, eq - b);
        while (!key.empty() && (key.back() == ' ' || key.back() == '\t')) key.pop_back();
        std::transform(key.begin(), key.end(), key.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
        std::string v;
        size_t next;
        if (eq + 1 < contentType.size() && contentType[eq + 1] == '"') {
            const size_t close = contentType.find('"', eq + 2);
            v = contentType.substr(eq + 2, close == std::string::npos ? std::string::npos : close - eq - 2);
            next = close == std::string::npos ? std::string::npos : contentType.find(';', close);
        } else {
            next = contentType.find(';', eq);
            v = contentType.substr(eq + 1, next == std::string::npos ? std::string::npos : next - eq - 1);
            while (!v.empty() && (v.back() == ' ' || v.back() == '\t')) v.pop_back();
        }
        if (key == name) return v;
        pos = next;
    }
    return {};
}

// A written instance, still under its temporary name, and the name it is to have.
using OnInstance = std::function<void(std::unique_ptr<AtomicFile>, const fs::path&)>;

// A multipart/related body (RFC 2046 §5.1) parsed as it streams in: each part's content goes to a
// temporary file in the folder, handed on with its name SOP_INSTANCE_UID.dcm when the part's closing
// delimiter arrives. At most one part's headers, a delimiter's length and 256 KiB of a part are held in memory.
class MultipartInstances {
public:
    MultipartInstances(const PacsNode& node, fs::path dir, const std::string& contentType, OnInstance onInstance)
        : node_(node), dir_(std::move(dir)), onInstance_(std::move(onInstance)) {
        std::string lower = contentType;
        std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
        if (lower.rfind("multipart/related", 0) != 0)
            throw NetworkError(describe(node_) + ": WADO-RS: the answer is '" + contentType + "', not multipart/related");
        const std::string boundary = contentTypeParameter(contentType, "boundary");
        if (boundary.empty() || boundary.size() > 70)  // RFC 2046 §5.1.1: 1 to 70 characters
            throw NetworkError(describe(node_) + ": WADO-RS: the multipart answer has no usable boundary ('" + contentType + "')");
        // The body is read as if preceded by CRLF, so the first delimiter looks like the others.
        delimiter_ = "\r\n--" + boundary;
        buffer_ = "\r\n";
    }

    void feed(std::string_view bytes) {
        buffer_.append(bytes);
        for (;;) {
            if (state_ == State::Preamble || state_ == State::Body) {
                const size_t at = buffer_.find(delimiter_);
                const size_t safe = at != std::string::npos ? at
                                    : buffer_.size() >= delimiter_.size() ? buffer_.size() - delimiter_.size() + 1
                                                                          : 0;
                if (state_ == State::Body && safe > 0) {
                    // libcurl hands the body on in 16 KiB pieces: gathered, a 512 KiB instance is
                    // two writes, not 32.
                    unwritten_.append(buffer_, 0, safe);
                    if (unwritten_.size() >= kWriteSize) writePart();
                }
                buffer_.erase(0, safe);
                if (at == std::string::npos) return;
                buffer_.erase(0, delimiter_.size());
                if (state_ == State::Body) {
                    writePart();
                    finishPart();
                }
                state_ = State::AfterDelimiter;
            }
            if (state_ == State::AfterDelimiter) {
                if (buffer_.size() < 2) return;
                if (buffer_.compare(0, 2, "--") == 0) {
                    state_ = State::End;
                    buffer_.clear();
                    return;
                }
                // Transport padding (spaces, tabs) may follow the delimiter before its CRLF.
                const size_t crlf = buffer_.find("\r\n");
                if (crlf == std::string::npos) {
                    if (buffer_.size() > 1024) malformed("a delimiter line is not ended");
                    return;
                }
                buffer_.erase(0, crlf + 2);
                state_ = State::Headers;
            }
            if (state_ == State::Headers) {
                const size_t end = buffer_.find("\r\n\r\n");
                const bool noHeaders = buffer_.rfind("\r\n", 0) == 0;
                if (end == std::string::npos && !noHeaders) {
                    if (buffer_.size() > 16384) malformed("a part's headers are longer than 16 KiB");
                    return;
                }
                const std::string headers = noHeaders ? "" : buffer_.substr(0, end);
                buffer_.erase(0, noHeaders ? 2 : end + 4);
                checkPartHeaders(headers);
                part_ = std::make_unique<AtomicFile>(dir_ / ("wado-rs-part" + std::to_string(parts_++)));
                state_ = State::Body;
            }
            if (state_ == State::End) {
                buffer_.clear();  // the epilogue
                return;
            }
        }
    }

    // After the last byte: a body without its closing delimiter was cut short.
    void finish(const std::string& what) {
        if (state_ != State::End) {
            part_.reset();  // removes the temporary file of the part under way
            throw NetworkError(describe(node_) + ": " + what + ": the multipart answer was truncated (it ended without its closing boundary); the incomplete instance was not kept");
        }
    }

private:
    enum class State { Preamble, AfterDelimiter, Headers, Body, End };
    static constexpr size_t kWriteSize = size_t(256) << 10;

    void writePart() {
        part_->write(unwritten_);
        unwritten_.clear();
    }

    [[noreturn]] void malformed(const std::string& why) {
        part_.reset();
        throw NetworkError(describe(node_) + ": WADO-RS: the multipart answer is malformed: " + why);
    }

    void checkPartHeaders(const std::string& headers) {
        std::string lower = headers;
        std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
        const size_t ct = lower.find("content-type:");
        if (ct != std::string::npos) {
            const size_t b = lower.find_first_not_of(" \t", ct + 13);
            if (b == std::string::npos || lower.compare(b, 17, "application/dicom") != 0 || lower.compare(b, 22, "application/dicom+json") == 0)
                malformed("a part is '" + headers.substr(b == std::string::npos ? ct : b, 60) + "', not application/dicom");
        }
    }

    void finishPart() {
        registerDecoders();
        refuseUndecodable();
        DcmFileFormat ff;
        std::string uid;
        OFString v;
        if (ff.loadFile(part_->temporaryPath().c_str(), EXS_Unknown, EGL_noChange, 4096, ERM_autoDetect).good() &&
            ff.getDataset()->findAndGetOFString(DCM_SOPInstanceUID, v).good())
            uid = v.c_str();
        if (!isUid(uid)) malformed("a part is not a DICOM file with a SOP Instance UID ('" + uid + "')");
        onInstance_(std::move(part_), instancePath(dir_, uid));
    }

    // transfer-syntax=* lets the archive send an instance as it holds it, also in a syntax the
    // importer cannot decode (HTJ2K, JPEG XL, video): such an instance would be kept and fail only
    // when read. Read from the file meta information, before the data set (which DCMTK may not even
    // parse in an unknown syntax).
    void refuseUndecodable() {
        DcmFileFormat meta;
        OFString ts, sop;
        if (meta.loadFile(part_->temporaryPath().c_str(), EXS_Unknown, EGL_noChange, 4096, ERM_metaOnly).bad() ||
            meta.getMetaInfo()->findAndGetOFString(DCM_TransferSyntaxUID, ts).bad())
            return;  // no file meta: the data set's own checks below say what is wrong
        if (isDecodableTransferSyntax(ts.c_str())) return;
        meta.getMetaInfo()->findAndGetOFString(DCM_MediaStorageSOPInstanceUID, sop);
        const DcmXfer xfer(ts.c_str());
        part_.reset();  // removes the temporary file
        throw InputError(describe(node_) + ": WADO-RS sent instance " + std::string(sop.c_str()) + " in transfer syntax " +
                         std::string(ts.c_str()) +
                         (xfer.getXfer() == EXS_Unknown ? std::string(" (unknown to DCMTK)") : " (" + std::string(xfer.getXferName()) + ")") +
                         ", which hdrvr cannot decode; it was not kept. The archive can send it transcoded: ask its "
                         "administrator, or retrieve it by C-GET, where only decodable syntaxes are proposed");
    }

    const PacsNode& node_;
    fs::path dir_;
    OnInstance onInstance_;
    std::string delimiter_, buffer_, unwritten_;
    State state_ = State::Preamble;
    std::unique_ptr<AtomicFile> part_;
    int parts_ = 0;
};

// One WADO-RS GET of `path` into `dir`; `onInstance` for each instance as it is written.
void wado(Http& http, const std::string& path, const fs::path& dir, const OnInstance& onInstance) {
    Request r;
    r.url = baseUrl(http.node()) + path;
    // transfer-syntax=*: each instance as the archive holds it (PS3.18 §8.7.3.5.2); the importer
    // decodes the compressed syntaxes an archive keeps, and no transcoding changes a voxel.
    r.accept = "multipart/related; type=\"application/dicom\"; transfer-syntax=*";
    r.what = "WADO-RS retrieve";
    std::optional<MultipartInstances> parts;
    r.onBody = [&](std::string_view b, const std::string& contentType) {
        if (!parts) parts.emplace(http.node(), dir, contentType, onInstance);  // the headers are in before the body
        parts->feed(b);
    };
    http.perform(r);
    if (!parts) throw NetworkError(describe(http.node()) + ": WADO-RS retrieve: an empty answer, no multipart body");
    parts->finish(r.what);
}

std::string randomBoundary() {
    std::random_device rd;
    std::string b = "hdrvr-";
    static const char* hex = "0123456789abcdef";
    for (int i = 0; i < 32; ++i) b += hex[rd() & 15];
    return b;
}

}  // namespace

void echo(const PacsNode& node, const PacsTimeouts& timeouts) {
    Http http(node, timeouts);
    bool truncated = false;
    qido(http, "/studies", "", 0, truncated, "QIDO-RS search");  // limit=1: any answer will do
}

FindResult findStudies(const PacsNode& node, const PacsTimeouts& timeouts, const StudyQuery& query, bool withSeries, size_t maxStudies) {
    if (!query.studyInstanceUid.empty()) checkUid(query.studyInstanceUid, "study instance UID");
    std::string params = "includefield=00081030&includefield=00201208&includefield=00080061";
    const auto key = [&](const char* name, const std::string& v) {
        if (!v.empty()) params += std::string("&") + name + "=" + escape(v);
    };
    key("PatientID", query.patientId);
    key("PatientName", query.patientName);
    key("StudyDate", studyDateKey(query));
    key("ModalitiesInStudy", query.modality);
    key("AccessionNumber", query.accessionNumber);
    key("StudyDescription", query.studyDescription);
    key("StudyInstanceUID", query.studyInstanceUid);
    Http http(node, timeouts);
    FindResult out;
    for (const json& o : qido(http, "/studies", params, maxStudies, out.truncated, "QIDO-RS study search")) {
        StudyMatch m;
        m.studyInstanceUid = value(o, "0020000D");
        m.studyDate = value(o, "00080020");
        m.studyDescription = value(o, "00081030");
        m.accessionNumber = value(o, "00080050");
        m.modalitiesInStudy = value(o, "00080061");
        m.patientId = value(o, "00100020");
        m.patientName = value(o, "00100010");
        m.instances = count(o, "00201208");
        if (isUid(m.studyInstanceUid)) out.studies.push_back(std::move(m));
    }
    sortStudies(out.studies);
    if (withSeries)
        for (StudyMatch& s : out.studies) s.series = findSeries(http, s.studyInstanceUid, query.modality);
    return out;
}

RetrieveResult retrieve(const PacsNode& node, const PacsTimeouts& timeouts, const std::string& studyUid, const std::string& seriesUid,
                        const fs::path& outDir, const ProgressCallback& progress) {
    checkUid(studyUid, "study instance UID");
    if (!seriesUid.empty()) checkUid(seriesUid, "series instance UID");
    createInstanceFolder(outDir);
    Http http(node, timeouts);
    RetrieveResult result;
    struct Plan {
        std::string series;
        std::vector<std::string> missing;
        bool whole = false;
    };
    std::vector<Plan> plans;
    std::set<std::string> wanted;  // listed and not in the folder
    std::int64_t unlisted = 0;     // instances of the series asked for whole without a list, by the archive's count
    // Into a folder that holds no instance, each series is asked for whole with the count the
    // series search gives (listing a series' instances costs an archive like Orthanc about 1 ms an
    // instance, as long as the transfer itself); a series without a count, or a folder that holds
    // instances already, is listed first, so only the missing ones are fetched.
    const bool listFirst = holdsInstances(outDir);
    std::vector<SeriesMatch> toFetch;
    if (!listFirst || seriesUid.empty()) {
        for (SeriesMatch& s : findSeries(http, studyUid, ""))
            if (seriesUid.empty() || s.seriesInstanceUid == seriesUid) toFetch.push_back(std::move(s));
    } else {
        toFetch.push_back(SeriesMatch{seriesUid, {}, {}, {}, {}});
    }
    for (const SeriesMatch& s : toFetch) {
        if (!listFirst && s.instances && *s.instances > 0) {
            result.expected += *s.instances;
            unlisted += *s.instances;
            plans.push_back(Plan{s.seriesInstanceUid, {}, true});
            continue;
        }
        Plan p{s.seriesInstanceUid, {}, false};
        const std::vector<std::string> uids = findInstances(http, studyUid, s.seriesInstanceUid);
        std::int64_t here = 0;
        for (const std::string& uid : uids) {
            ++result.expected;
            std::error_code ec;
            if (fs::is_regular_file(instancePath(outDir, uid), ec))
                ++here;
            else {
                p.missing.push_back(uid);
                wanted.insert(uid);
            }
        }
        result.present += here;
        p.whole = here == 0;
        if (!p.missing.empty()) plans.push_back(std::move(p));
    }
    if (result.expected == 0)
        throw InputError(describe(node) + ": the archive holds no instance of study " + studyUid +
                         (seriesUid.empty() ? "" : ", series " + seriesUid) + " (unknown study or series)");
    const auto report = [&] {
        if (progress && !progress("retrieve", result.present + result.received, result.expected, "instances")) throw Cancelled();
    };
    // Made durable in batches as a C-GET's instances are (core/output_set.h AtomicFileBatch); on an
    // error or a cancel its destruction still puts in place every instance that came whole.
    AtomicFileBatch batch;
    const auto take = [&](AtomicFileBatch::Committed&& c) {
        result.files.insert(result.files.end(), c.files.begin(), c.files.end());
        if (!c.errors.empty()) throw OutputError(describe(node) + ": WADO-RS retrieve: " + c.errors.front());
    };
    const OnInstance onInstance = [&](std::unique_ptr<AtomicFile> part, const fs::path& file) {
        take(batch.add(std::move(part), file));
        ++result.received;
        report();
    };
    report();
    for (const Plan& p : plans) {
        const std::string series = "/studies/" + studyUid + "/series/" + p.series;
        if (p.whole)
            wado(http, series, outDir, onInstance);
        else
            for (const std::string& uid : p.missing) wado(http, series + "/instances/" + uid, outDir, onInstance);
    }
    take(batch.commit());
    std::int64_t missing = 0;
    for (const std::string& uid : wanted) {
        std::error_code ec;
        if (!fs::is_regular_file(instancePath(outDir, uid), ec)) ++missing;
    }
    // What came beyond the listed ones counts against the series asked for by their count.
    const std::int64_t listedCame = static_cast<std::int64_t>(wanted.size()) - missing;
    missing += std::max<std::int64_t>(0, unlisted - (result.received - listedCame));
    if (missing > 0)
        throw InputError(describe(node) + ": WADO-RS retrieve: " + std::to_string(missing) + " of " + std::to_string(result.expected) +
                         " instances the archive holds did not come (what arrived is kept; run it again to fetch the rest)");
    return result;
}

SendResult sendFiles(const PacsNode& node, const PacsTimeouts& timeouts, const std::vector<fs::path>& inputs, const ProgressCallback& progress) {
    SendResult out;
    const std::vector<SendItem> items = collectSendItems(inputs, out);
    Http http(node, timeouts);
    const auto total = static_cast<std::int64_t>(items.size());
    // Batches bound one request's size and let a cancel or a progress report come between them.
    constexpr size_t kBatch = 64;
    for (size_t first = 0; first < items.size(); first += kBatch) {
        if (progress && !progress("send", static_cast<std::int64_t>(first), total, "instances")) throw Cancelled();
        const size_t last = std::min(items.size(), first + kBatch);
        const std::string boundary = randomBoundary();
        // The body: for each file a part header and the file's bytes, read as libcurl asks.
        struct Piece {
            std::string text;
            fs::path file;
            std::uintmax_t size = 0;
        };
        std::vector<Piece> pieces;
        curl_off_t size = 0;
        for (size_t i = first; i < last; ++i) {
            std::error_code ec;
            const std::uintmax_t n = fs::file_size(items[i].file, ec);
            if (ec) throw InputError("cannot read " + items[i].file.string() + ": " + ec.message());
            pieces.push_back({"--" + boundary + "\r\nContent-Type: application/dicom\r\nContent-Length: " + std::to_string(n) + "\r\n\r\n", {}, 0});
            pieces.push_back({{}, items[i].file, n});
            pieces.push_back({"\r\n", {}, 0});
        }
        pieces.push_back({"--" + boundary + "--\r\n", {}, 0});
        for (const Piece& p : pieces) size += static_cast<curl_off_t>(p.file.empty() ? p.text.size() : p.size);
        size_t piece = 0, offset = 0;
        std::ifstream in;
        Request r;
        r.method = "POST";
        r.url = baseUrl(node) + "/studies";
        r.accept = kJson;
        r.what = "STOW-RS store";
        r.headers = {"Content-Type: multipart/related; type=\"application/dicom\"; boundary=" + boundary};
        r.bodySize = size;
        r.readBody = [&](char* buf, size_t cap) -> size_t {
            while (piece < pieces.size()) {
                const Piece& p = pieces[piece];
                if (p.file.empty()) {
                    const size_t n = std::min(cap, p.text.size() - offset);
                    std::copy_n(p.text.data() + offset, n, buf);
                    offset += n;
                    if (offset == p.text.size()) ++piece, offset = 0;
                    if (n > 0) return n;
                    continue;
                }
                if (!in.is_open()) {
                    in.open(p.file, std::ios::binary);
                    if (!in) throw InputError("cannot read " + p.file.string());
                }
                const size_t want = static_cast<size_t>(std::min<std::uintmax_t>(cap, p.size - offset));
                in.read(buf, static_cast<std::streamsize>(want));
                const auto got = static_cast<size_t>(in.gcount());
                if (got != want) throw InputError("cannot read " + p.file.string() + ": it changed while being sent");
                offset += got;
                if (offset == p.size) {
                    in.close();
                    ++piece, offset = 0;
                }
                if (got > 0) return got;
            }
            return 0;
        };
        std::string body;
        r.onBody = [&](std::string_view b, const std::string&) {
            if (body.size() < (std::size_t(64) << 20)) body.append(b);
        };
        // 409: none stored (PS3.18 §10.5.3.1); its body still names the failures, read like a 202's.
        r.alsoOk = 409;
        const long status = http.perform(r).status;
        std::set<std::string> failedUids;
        std::map<std::string, std::string> reasons;
        if ((status == 202 || status == 409) && body.find_first_not_of(" \r\n\t") != std::string::npos) {
            try {
                const json j = json::parse(body);
                const json& o = j.is_array() && !j.empty() ? j.at(0) : j;
                if (o.is_object() && o.contains("00081198") && o.at("00081198").contains("Value"))
                    for (const json& f : o.at("00081198").at("Value")) {
                        const std::string uid = value(f, "00081155");
                        failedUids.insert(uid);
                        reasons[uid] = value(f, "00081197");
                    }
            } catch (const json::exception& e) {
                throw NetworkError(describe(node) + ": STOW-RS store: the answer is not DICOM JSON: " + e.what());
            }
        }
        for (size_t i = first; i < last; ++i) {
            const bool failed = status == 409 || failedUids.count(items[i].sopInstanceUid) > 0;
            if (!failed) {
                ++out.sent;
                continue;
            }
            ++out.failed;
            const std::string reason = reasons[items[i].sopInstanceUid];
            out.failures.push_back(items[i].file.string() + ": refused" +
                                   (status == 409 ? " (HTTP 409: none of the batch stored)" : "") +
                                   (reason.empty() ? "" : " with failure reason " + reason));
        }
    }
    if (progress && !progress("send", total, total, "instances")) throw Cancelled();
    return out;
}

}  // namespace hdrvr::dicom::net::dicomweb
