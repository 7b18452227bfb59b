#include "dicom/net/study_cache.h"

#include "core/error.h"
#include "core/output_set.h"
#include "dicom/uid.h"

#include <algorithm>
#include <cstdlib>
#include <system_error>

namespace hdrvr::dicom::net {
namespace fs = std::filesystem;

namespace {

constexpr const char* kLastUsed = ".last-used";

void checkUid(const std::string& uid, const char* what) {
    if (!isValidUid(uid))
        throw InputError(std::string("study cache: ") + what + " '" + uid + "' is not a DICOM UID (digits and dots, at most 64 characters)");
}

std::uint64_t folderBytes(const fs::path& dir) {
    std::uint64_t bytes = 0;
    std::error_code ec;
    for (fs::recursive_directory_iterator it(dir, fs::directory_options::skip_permission_denied, ec), end; !ec && it != end;
         it.increment(ec)) {
        std::error_code e2;
        if (it->is_regular_file(e2)) {
            const auto n = it->file_size(e2);
            if (!e2) bytes += n;
        }
    }
    return bytes;
}

}  // namespace

fs::path defaultStudyCacheFolder() {
    // XDG Base Directory Specification: $XDG_CACHE_HOME when set to an absolute path, else ~/.cache.
    if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg && *xdg && fs::path(xdg).is_absolute())
        return fs::path(xdg) / "hdrvr" / "studies";
    if (const char* home = std::getenv("HOME"); home && *home) return fs::path(home) / ".cache" / "hdrvr" / "studies";
    return {};
}

StudyCache::StudyCache(fs::path folder, std::uint64_t maxBytes) : folder_(std::move(folder)), maxBytes_(maxBytes) {
    if (folder_.empty()) throw InputError("study cache: no folder (set cache.folder in pacs.json, or HOME)");
    if (maxBytes_ == 0) throw InputError("study cache: a size limit of 0 bytes; expected more than 0");
}

fs::path StudyCache::studyFolder(const std::string& studyUid) const {
    checkUid(studyUid, "Study Instance UID");
    return folder_ / studyUid;
}

fs::path StudyCache::seriesFolder(const std::string& studyUid, const std::string& seriesUid) const {
    checkUid(seriesUid, "Series Instance UID");
    return studyFolder(studyUid) / seriesUid;
}

void StudyCache::touch(const std::string& studyUid) const { touch(studyUid, fs::file_time_type::clock::now()); }

void StudyCache::touch(const std::string& studyUid, fs::file_time_type when) const {
    const fs::path dir = studyFolder(studyUid);
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec) throw OutputError("study cache: cannot create " + dir.string() + ": " + ec.message());
    const fs::path marker = dir / kLastUsed;
    if (!fs::exists(marker, ec)) writeFileAtomically(marker, "");
    fs::last_write_time(marker, when, ec);
    if (ec) throw OutputError("study cache: cannot set the time of " + marker.string() + ": " + ec.message());
}

std::vector<CachedStudy> StudyCache::studies() const {
    std::vector<CachedStudy> out;
    std::error_code ec;
    if (!fs::is_directory(folder_, ec)) return out;
    for (fs::directory_iterator it(folder_, ec), end; !ec && it != end; it.increment(ec)) {
        std::error_code e2;
        const std::string name = it->path().filename().string();
        if (!it->is_directory(e2) || !isValidUid(name)) continue;
        CachedStudy s;
        s.studyInstanceUid = name;
        s.bytes = folderBytes(it->path());
        const fs::path marker = it->path() / kLastUsed;
        s.lastUsed = fs::exists(marker, e2) ? fs::last_write_time(marker, e2) : fs::last_write_time(it->path(), e2);
        out.push_back(std::move(s));
    }
    std::sort(out.begin(), out.end(), [](const CachedStudy& a, const CachedStudy& b) {
        return a.lastUsed != b.lastUsed ? a.lastUsed < b.lastUsed : a.studyInstanceUid < b.studyInstanceUid;
    });
    return out;
}

std::uint64_t StudyCache::totalBytes() const {
    std::uint64_t total = 0;
    for (const CachedStudy& s : studies()) total += s.bytes;
    return total;
}

std::vector<std::string> StudyCache::evict(const std::set<std::string>& protectedStudies) const {
    const std::vector<CachedStudy> all = studies();
    std::uint64_t total = 0;
    for (const CachedStudy& s : all) total += s.bytes;
    std::vector<std::string> removed;
    for (const CachedStudy& s : all) {
        if (total <= maxBytes_) break;
        if (protectedStudies.count(s.studyInstanceUid)) continue;
        const fs::path dir = folder_ / s.studyInstanceUid;
        // Out of the way first (a name that is no UID, so studies() skips it), then deleted.
        const fs::path doomed = uniqueTemporarySibling(dir);
        std::error_code ec;
        fs::rename(dir, doomed, ec);
        if (ec) throw OutputError("study cache: cannot remove " + dir.string() + ": " + ec.message());
        fs::remove_all(doomed, ec);
        if (ec) throw OutputError("study cache: cannot remove " + doomed.string() + ": " + ec.message());
        total -= s.bytes;
        removed.push_back(s.studyInstanceUid);
    }
    return removed;
}

}  // namespace hdrvr::dicom::net
