#pragma once
// The viewer's local cache of retrieved studies: one folder per study, one per series beneath it,
//   FOLDER/STUDY_INSTANCE_UID/SERIES_INSTANCE_UID/SOP_INSTANCE_UID.dcm
// as the DIMSE client writes them (each instance atomically; a retrieve into the same folder asks
// only for what is not there yet, so a cancelled retrieve resumes). The cache has a size limit:
// once over it, whole studies go, the least recently used first, never one the caller protects
// (the study being retrieved, the one open). Standard library only: no network, no DICOM parsing.
//
// When a study was last used is the modification time of its folder's ".last-used" file, set by
// touch(); a study without one counts from its folder's own time.
#include <cstdint>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

namespace hdrvr::dicom::net {

// $XDG_CACHE_HOME/hdrvr/studies, else $HOME/.cache/hdrvr/studies (XDG Base Directory
// Specification 0.8); empty when neither variable is set.
std::filesystem::path defaultStudyCacheFolder();

struct CachedStudy {
    std::string studyInstanceUid;
    std::uint64_t bytes = 0;                     // all files under its folder
    std::filesystem::file_time_type lastUsed{};  // see above
};

class StudyCache {
public:
    // `maxBytes` > 0. The folder is created on first use, not here.
    StudyCache(std::filesystem::path folder, std::uint64_t maxBytes);

    const std::filesystem::path& folder() const { return folder_; }
    std::uint64_t maxBytes() const { return maxBytes_; }

    // FOLDER/STUDY and FOLDER/STUDY/SERIES. The UIDs must be DICOM UIDs (PS3.5 §9.1: digits and
    // dots), which also keeps them from naming anything outside the folder; throws InputError
    // otherwise.
    std::filesystem::path studyFolder(const std::string& studyUid) const;
    std::filesystem::path seriesFolder(const std::string& studyUid, const std::string& seriesUid) const;

    // Marks the study used now (or at `when`), creating its folder. Throws OutputError naming the
    // file when it cannot be written.
    void touch(const std::string& studyUid) const;
    void touch(const std::string& studyUid, std::filesystem::file_time_type when) const;

    // The studies in the cache, least recently used first (ties by UID). Folders whose name is no
    // UID (a study being evicted, anything else) are left out.
    std::vector<CachedStudy> studies() const;
    std::uint64_t totalBytes() const;

    // Removes whole studies, least recently used first, until the cache holds at most maxBytes,
    // leaving those in `protectedStudies` whatever their age (so the cache may stay over its limit
    // when they alone exceed it). A study is first renamed out of the way, then deleted, so no
    // half-deleted study is ever taken for a cached one. Returns the UIDs removed, in that order.
    // Throws OutputError naming the folder when one cannot be removed.
    std::vector<std::string> evict(const std::set<std::string>& protectedStudies = {}) const;

private:
    std::filesystem::path folder_;
    std::uint64_t maxBytes_;
};

}  // namespace hdrvr::dicom::net
