#pragma once
// DIMSE services against one archive node, through DCMTK's dcmnet: C-ECHO, C-FIND (Study Root, study
// and series level), C-GET (retrieve over the same association), C-MOVE (to hdrvr's own C-STORE
// SCP, listening while the move runs) and C-STORE (send). Every call opens its own association and
// releases it before it returns; nothing here logs patient data.
//
// Errors name the node. A node that cannot be reached, does not answer within the configured
// timeouts or drops the association mid-transfer throws NetworkError; one that answers but rejects
// the association (a wrong called or calling AE title) or refuses the request throws InputError; a
// cancel through the progress callback throws Cancelled.
//
// Retrieved instances are written one file per instance, OUT/SOP_INSTANCE_UID.dcm, each atomically
// (a temporary sibling renamed into place once written and synced): a retrieve that fails or is
// cancelled leaves only complete instances, and the next retrieve of the same study or series into
// the same folder asks the archive only for the instances not there yet.
//
// A DICOMweb node (an http(s):// URL) is served by the same calls through dicomweb_client.h:
// echo by a QIDO-RS search, findStudies by QIDO-RS, getStudy by WADO-RS, sendFiles by STOW-RS;
// moveStudy throws InputError (C-MOVE is DIMSE only).
#include "core/progress.h"
#include "dicom/net/pacs_config.h"

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace hdrvr::dicom::net {

struct DimseSettings {
    std::string callingAeTitle = "HDRVR";  // ours: calling AE title, and C-MOVE destination
    PacsTimeouts timeouts;
    int scpPort = 11112;                   // where our C-STORE SCP listens during a C-MOVE
};

// C-ECHO (Verification). Throws as above.
void echo(const PacsNode& node, const DimseSettings& settings);

// The matching keys of a Study Root C-FIND. Empty: not matched on. Dates are DICOM dates YYYYMMDD;
// a range is from..to inclusive, either end open. Patient name and description may hold the
// wildcards * and ? (PS3.4 C.2.2.2.4).
struct StudyQuery {
    std::string patientId, patientName, dateFrom, dateTo, modality, accessionNumber, studyDescription, studyInstanceUid;
};

struct SeriesMatch {
    std::string seriesInstanceUid, modality, seriesDescription;
    std::optional<int> seriesNumber;
    std::optional<int> instances;  // NumberOfSeriesRelatedInstances, when the archive says
};

struct StudyMatch {
    std::string studyInstanceUid, studyDate, studyDescription, accessionNumber, modalitiesInStudy;
    std::string patientId, patientName;  // PHI: the caller decides whether to show them
    std::optional<int> instances;        // NumberOfStudyRelatedInstances
    std::vector<SeriesMatch> series;     // filled when findStudies is asked for series
};

struct FindResult {
    std::vector<StudyMatch> studies;
    bool truncated = false;  // more studies matched than `maxStudies`; the rest were cancelled
};

// C-FIND at STUDY level, then, with `withSeries`, at SERIES level for each study found (only the
// series of `query.modality` when that is set). At most `maxStudies` studies are kept: beyond
// that the query is cancelled (C-CANCEL) and the result marked truncated, so a query that matches
// the whole archive stays bounded in memory.
FindResult findStudies(const PacsNode& node, const DimseSettings& settings, const StudyQuery& query, bool withSeries,
                       std::size_t maxStudies = 1000);

struct RetrieveResult {
    std::int64_t expected = 0;  // instances the archive holds for the request
    std::int64_t received = 0;  // instances written by this call
    std::int64_t present = 0;   // instances already complete in the folder, not asked for again
    std::int64_t failed = 0;    // sub-operations the archive reported failed
    std::vector<std::filesystem::path> files;  // written by this call
};

// C-GET of a study, or of one series of it, into `outDir` (created when missing). Proposes the
// storage SOP classes of images with the transfer syntaxes the importer decodes. Progress: stage
// "retrieve", counting instances.
RetrieveResult getStudy(const PacsNode& node, const DimseSettings& settings, const std::string& studyUid,
                        const std::string& seriesUid, const std::filesystem::path& outDir,
                        const ProgressCallback& progress = {});

// The same by C-MOVE: our C-STORE SCP listens on settings.scpPort with settings.callingAeTitle
// while the archive sends; the archive must know that AE title and port (its modality list).
RetrieveResult moveStudy(const PacsNode& node, const DimseSettings& settings, const std::string& studyUid,
                         const std::string& seriesUid, const std::filesystem::path& outDir,
                         const ProgressCallback& progress = {});

struct SendResult {
    std::int64_t sent = 0, failed = 0;
    std::vector<std::string> skipped;  // "PATH: reason" for files that are not DICOM instances
    std::vector<std::string> failures; // "PATH: reason" for instances the archive refused
};

// C-STORE of `files` (files, or folders searched recursively) to the node, each in its own
// transfer syntax. Progress: stage "send", counting instances. A refused instance is counted and
// named, the rest are still sent.
SendResult sendFiles(const PacsNode& node, const DimseSettings& settings, const std::vector<std::filesystem::path>& files,
                     const ProgressCallback& progress = {});

}  // namespace hdrvr::dicom::net
