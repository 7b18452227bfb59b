#include "dicom/net/archive_client.h"

#include "core/error.h"

namespace hdrvr::dicom::net {
namespace {

class DimseArchiveClient : public ArchiveClient {
public:
    DimseArchiveClient(PacsNode node, DimseSettings settings) : node_(std::move(node)), settings_(std::move(settings)) {}
    const PacsNode& node() const override { return node_; }
    void echo() override { net::echo(node_, settings_); }
    FindResult find(const StudyQuery& query, std::size_t maxStudies) override {
        return findStudies(node_, settings_, query, true, maxStudies);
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
    if (!node.isDimse())
        throw InputError("node '" + node.name + "' (" + node.url + ") is a DICOMweb node; this build queries and retrieves by DIMSE only");
    DimseSettings s;
    s.callingAeTitle = config.aeTitle;
    s.timeouts = config.timeouts;
    s.scpPort = config.scpPort;
    return std::make_unique<DimseArchiveClient>(node, s);
}

}  // namespace hdrvr::dicom::net
