#include "dicom/net/archive_client.h"

namespace hdrvr::dicom::net {
namespace {

// The DIMSE calls of dimse_client.h, which hand a DICOMweb node to dicomweb_client.h themselves.
class NodeClient : public ArchiveClient {
public:
    NodeClient(PacsNode node, DimseSettings settings) : node_(std::move(node)), settings_(std::move(settings)) {}
    const PacsNode& node() const override { return node_; }
    void echo() override { net::echo(node_, settings_); }
    FindResult find(const StudyQuery& query, std::size_t maxStudies, bool withSeries) override {
        return findStudies(node_, settings_, query, withSeries, maxStudies);
    }
    std::vector<SeriesMatch> findSeries(const std::string& studyUid) override {
        StudyQuery q;
        q.studyInstanceUid = studyUid;
        FindResult r = findStudies(node_, settings_, q, true, 1);
        return r.studies.empty() ? std::vector<SeriesMatch>{} : std::move(r.studies.front().series);
    }
    RetrieveResult retrieve(const std::string& studyUid, const std::string& seriesUid, const std::filesystem::path& outDir,
                            const ProgressCallback& progress) override {
        return getStudy(node_, settings_, studyUid, seriesUid, outDir, progress);
    }
    SendResult send(const std::vector<std::filesystem::path>& files, const ProgressCallback& progress) override {
        return sendFiles(node_, settings_, files, progress);
    }

private:
    PacsNode node_;
    DimseSettings settings_;
};

}  // namespace

std::unique_ptr<ArchiveClient> makeArchiveClient(const PacsNode& node, const PacsConfig& config) {
    DimseSettings s;
    s.callingAeTitle = config.aeTitle;
    s.timeouts = config.timeouts;
    s.scpPort = config.scpPort;
    return std::make_unique<NodeClient>(node, s);
}

}  // namespace hdrvr::dicom::net
