#pragma once
// One archive node behind one small interface, whatever protocol reaches it: the viewer's
// Query/Retrieve and Send to PACS call this and nothing protocol-specific: DIMSE (dimse_client.h)
// or DICOMweb (dicomweb_client.h: QIDO-RS, WADO-RS, STOW-RS), as the node says. Errors and
// cancellation as there: NetworkError (unreachable, timed out, dropped), InputError (rejected,
// refused), Cancelled (through the progress callback); each message names the node.
#include "dicom/net/dimse_client.h"
#include "dicom/net/pacs_config.h"

#include <memory>

namespace hdrvr::dicom::net {

class ArchiveClient {
public:
    virtual ~ArchiveClient() = default;
    virtual const PacsNode& node() const = 0;
    virtual void echo() = 0;
    // Studies, with `withSeries` also their series, at most `maxStudies` (the rest cut off:
    // FindResult::truncated).
    virtual FindResult find(const StudyQuery& query, std::size_t maxStudies, bool withSeries) = 0;
    // The series of one study (an unknown study: none).
    virtual std::vector<SeriesMatch> findSeries(const std::string& studyUid) = 0;
    // One series (or with seriesUid "" the whole study) into `outDir`, one file per instance written
    // atomically; what is complete there already is not fetched again.
    virtual RetrieveResult retrieve(const std::string& studyUid, const std::string& seriesUid, const std::filesystem::path& outDir,
                                    const ProgressCallback& progress) = 0;
    virtual SendResult send(const std::vector<std::filesystem::path>& files, const ProgressCallback& progress) = 0;
};

// The client for `node` with our AE title, SCP port and timeouts from `config`. Retrieval is by
// C-GET for a DIMSE node (no inbound port needed), WADO-RS for a DICOMweb one.
std::unique_ptr<ArchiveClient> makeArchiveClient(const PacsNode& node, const PacsConfig& config);

}  // namespace hdrvr::dicom::net
