#include "dicom/net/dimse_client.h"

#include "core/error.h"
#include "dicom/dcmtk_io.h"
#include "core/output_set.h"
#include "dicom/dicom_file_writer.h"
#include "dicom/net/dicomweb_client.h"
#include "dicom/net/instance_folder.h"

#include <dcmtk/config/osconfig.h>
#include <dcmtk/dcmdata/dcdeftag.h>
#include <dcmtk/dcmdata/dcfilefo.h>
#include <dcmtk/dcmdata/dcuid.h>
#include <dcmtk/dcmnet/diutil.h>
#include <dcmtk/dcmnet/scp.h>
#include <dcmtk/dcmnet/scu.h>
#include <dcmtk/dcmtls/tlslayer.h>

#include <stdlib.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <thread>

namespace hdrvr::dicom::net {
namespace fs = std::filesystem;

namespace {

// Uncompressed first (what every archive can send without transcoding), then each compressed one in
// a context of its own so that the archive can send an instance as it holds it.
const std::vector<std::string>& kUncompressed = uncompressedTransferSyntaxes();
const std::vector<std::string>& kCompressed = compressedTransferSyntaxes();
// The image storage classes a retrieve accepts: 12 classes × (1 + 9) contexts = 120 of the 128
// presentation contexts an association may propose (PS3.8 §9.3.2.2: odd IDs 1..255).
const std::vector<std::string> kImageStorage = {UID_CTImageStorage,
                                                UID_EnhancedCTImageStorage,
                                                UID_MRImageStorage,
                                                UID_EnhancedMRImageStorage,
                                                UID_SecondaryCaptureImageStorage,
                                                UID_MultiframeGrayscaleWordSecondaryCaptureImageStorage,
                                                UID_MultiframeGrayscaleByteSecondaryCaptureImageStorage,
                                                UID_MultiframeTrueColorSecondaryCaptureImageStorage,
                                                UID_PositronEmissionTomographyImageStorage,
                                                UID_NuclearMedicineImageStorage,
                                                UID_XRayAngiographicImageStorage,
                                                UID_ComputedRadiographyImageStorage};

OFList<OFString> ofList(const std::vector<std::string>& v) {
    OFList<OFString> out;
    for (const auto& s : v) out.push_back(OFString(s.c_str()));
    return out;
}

std::string describe(const PacsNode& n) {
    const std::string address = n.aeTitle + "@" + n.host + ":" + std::to_string(n.port);
    return "node '" + n.name + "'" + (n.name == address ? "" : " (" + address + ")");
}

Sint32 seconds(double s) { return static_cast<Sint32>(std::max(1.0, std::ceil(s))); }

std::string statusText(Uint16 status) {
    char b[8];
    std::snprintf(b, sizeof b, "%04X", status);
    return std::string("0x") + b;
}

std::string text(DcmItem* ds, const DcmTagKey& tag) {
    OFString v;
    if (ds && ds->findAndGetOFStringArray(tag, v).good()) return std::string(v.c_str());
    return {};
}

std::optional<int> number(DcmItem* ds, const DcmTagKey& tag) {
    const std::string t = text(ds, tag);
    if (t.empty()) return std::nullopt;
    try {
        size_t used = 0;
        const long v = std::stol(t, &used);
        if (v < 0 || v > 1'000'000'000) return std::nullopt;
        return static_cast<int>(v);
    } catch (const std::exception&) {
        return std::nullopt;
    }
}

// DCMTK as Debian builds it (3.6.7) leaves Nagle's algorithm on for its associations unless the
// environment says TCP_NODELAY=1, which dcmnet reads at each connection. With Nagle on, a PDU's
// header and its body wait for the peer's delayed ACK: ~45 ms per message on loopback, measured with
// strace against Orthanc (100 ms per instance of a C-GET, whatever its size). Set once, before the
// first association: at static initialisation, while the process has one thread (setenv races with
// getenv in others). A site that wants Nagle exports TCP_NODELAY=0 and keeps it.
[[maybe_unused]] const bool kNagleOff = ::setenv("TCP_NODELAY", "1", /*overwrite=*/0) == 0;

// Pending statuses of C-FIND, C-GET and C-MOVE (PS3.4 C.4.1.1.4, C.4.2.1.5, C.4.3.1.4).
bool isPending(Uint16 s) { return s == STATUS_Pending || s == 0xFF01; }

// DIMSE over TLS (PS3.15 Annex B.1, the BCP 195 profile): the archive's certificate verified
// against the node's tls.ca_file; hdrvr's own certificate offered when configured. A base of the
// Scu, declared before DcmSCU, so that the layer outlives the association and network DcmSCU
// drops in its destructor.
class TlsLayer {
protected:
    explicit TlsLayer(const PacsNode& node) {
        if (!node.tls) return;
        const auto fail = [&](const std::string& what, const OFCondition& c) {
            throw InputError("node '" + node.name + "': TLS: " + what + ": " + c.text());
        };
        layer_ = std::make_unique<DcmTLSTransportLayer>(NET_REQUESTOR, nullptr, OFTrue);
        if (!*layer_) throw Error("node '" + node.name + "': TLS: DCMTK cannot set up OpenSSL");
        OFCondition c = layer_->setTLSProfile(TSP_Profile_BCP195);
        if (c.good()) c = layer_->activateCipherSuites();
        if (c.bad()) fail("cannot activate the BCP 195 cipher suites", c);
        c = layer_->addTrustedCertificateFile(node.tls->caFile.c_str(), DCF_Filetype_PEM);
        if (c.bad()) fail("tls.ca_file " + node.tls->caFile.string() + " holds no PEM certificate", c);
        if (!node.tls->certificate.empty()) {
            c = layer_->setPrivateKeyFile(node.tls->privateKey.c_str(), DCF_Filetype_PEM);
            if (c.bad()) fail("tls.private_key " + node.tls->privateKey.string() + " is not a PEM private key", c);
            c = layer_->setCertificateFile(node.tls->certificate.c_str(), DCF_Filetype_PEM);
            if (c.bad()) fail("tls.certificate " + node.tls->certificate.string() + " is not a PEM certificate", c);
            if (!layer_->checkPrivateKeyMatchesCertificate())
                throw InputError("node '" + node.name + "': TLS: tls.private_key does not belong to tls.certificate " +
                                 node.tls->certificate.string());
        }
        layer_->setCertificateVerification(DCV_requireCertificate);
    }
    std::unique_ptr<DcmTLSTransportLayer> layer_;
};

class Scu : private TlsLayer, public DcmSCU {
public:
    Scu(const PacsNode& node, const DimseSettings& s) : TlsLayer(node), node_(node), settings_(s) {
        if (!node.isDimse())
            throw InputError(describe(node) + " is a DICOMweb node (" + node.url + "); this command needs a DIMSE node (AET@HOST:PORT)");
        registerDecoders();  // also keeps DCMTK's logger quiet: library code never prints
        checkAeTitle(s.callingAeTitle, "calling AE title");
        setAETitle(s.callingAeTitle.c_str());
        setPeerAETitle(node.aeTitle.c_str());
        setPeerHostName(node.host.c_str());
        setPeerPort(static_cast<Uint16>(node.port));
        setConnectionTimeout(seconds(s.timeouts.connect_s));
        setACSETimeout(static_cast<Uint32>(seconds(s.timeouts.acse_s)));
        setDIMSEBlockingMode(DIMSE_NONBLOCKING);
        setDIMSETimeout(static_cast<Uint32>(seconds(s.timeouts.dimse_s)));
        setMaxReceivePDULength(ASC_MAXIMUMPDUSIZE);
    }
    ~Scu() override {
        if (isConnected()) abortAssociation();
    }
    Scu(const Scu&) = delete;
    Scu& operator=(const Scu&) = delete;

    void add(const std::string& abstractSyntax, const std::vector<std::string>& xfers, T_ASC_SC_ROLE role = ASC_SC_ROLE_DEFAULT) {
        addPresentationContext(abstractSyntax.c_str(), ofList(xfers), role);
    }

    void connect() {
        OFCondition c = initNetwork();
        // The network and association parameters the layer attaches to exist once initNetwork ran.
        if (c.good() && layer_) c = useSecureConnection(layer_.get());
        if (c.good()) c = negotiateAssociation();
        if (c.good()) return;
        if (c == DUL_ASSOCIATIONREJECTED)
            throw InputError(describe(node_) + " rejected the association: check its AE title '" + node_.aeTitle +
                             "' and that it knows hdrvr's AE title '" + settings_.callingAeTitle + "'");
        if (c == NET_EC_NoAcceptablePresentationContexts)
            throw InputError(describe(node_) + " accepted none of the SOP classes and transfer syntaxes hdrvr proposed");
        // A TLS handshake that fails on a certificate: the node as configured (its CA) is wrong.
        if (node_.tls && std::string(c.text()).find("certificate") != std::string::npos)
            throw InputError(describe(node_) + ": TLS: the archive's certificate does not verify against tls.ca_file " +
                             node_.tls->caFile.string() + " (or it refused ours): " + c.text());
        throw NetworkError(describe(node_) + ": cannot open an association with " + node_.host + ":" + std::to_string(node_.port) +
                           " (timeouts_s: connect " + std::to_string(seconds(settings_.timeouts.connect_s)) + " s, acse " +
                           std::to_string(seconds(settings_.timeouts.acse_s)) + " s): " + c.text());
    }

    // A failed DIMSE exchange: the archive went silent or the connection was lost.
    [[noreturn]] void failTransfer(const std::string& service, const OFCondition& c) {
        if (isConnected()) abortAssociation();
        if (c == DIMSE_NODATAAVAILABLE)
            throw NetworkError(describe(node_) + ": no answer to the " + service + " within " +
                               std::to_string(seconds(settings_.timeouts.dimse_s)) + " s (timeouts_s.dimse)");
        throw NetworkError(describe(node_) + ": the " + service + " failed, the association was lost: " + c.text());
    }

    void release() {
        if (isConnected()) releaseAssociation();
    }

    T_ASC_PresentationContextID context(const std::string& abstractSyntax, const std::string& service) {
        const T_ASC_PresentationContextID id = findAnyPresentationContextID(abstractSyntax.c_str(), "");
        if (id == 0) throw InputError(describe(node_) + " does not offer " + service + " (" + abstractSyntax + ")");
        return id;
    }

    // C-FIND answers, one dataset at a time; `onMatch` returns false to have the query cancelled.
    std::function<bool(DcmDataset&)> onMatch;
    // C-STORE sub-operations of a C-GET: writes the instance, returns the C-STORE status.
    std::function<Uint16(DcmDataset*)> onStore;
    std::function<bool()> keepGoing;  // false: stop the C-GET (a cancel)
    Uint16 lastStatus = 0;
    Uint16 failedSubops = 0;
    std::int64_t subops = 0;  // sub-operations of the C-GETs, the most any response counted

protected:
    OFCondition handleFINDResponse(const T_ASC_PresentationContextID presID, QRResponse* response,
                                   OFBool& waitForNextResponse) override {
        waitForNextResponse = OFFalse;
        if (!response) return DIMSE_NULLKEY;
        lastStatus = response->m_status;
        if (isPending(response->m_status)) {
            waitForNextResponse = OFTrue;
            if (response->m_dataset && !cancelSent_ && onMatch && !onMatch(*response->m_dataset)) {
                cancelSent_ = true;
                sendCANCELRequest(presID);  // the archive ends the query with a final "cancelled" status
            }
        }
        return EC_Normal;
    }

    OFCondition handleCGETResponse(const T_ASC_PresentationContextID presID, RetrieveResponse* response,
                                   OFBool& continueCGETSession) override {
        if (response) {
            lastStatus = response->m_status;
            failedSubops = response->m_numberOfFailedSubops;
            subops = std::max<std::int64_t>(subops, std::int64_t(response->m_numberOfRemainingSubops) + response->m_numberOfCompletedSubops +
                     response->m_numberOfFailedSubops + response->m_numberOfWarningSubops);
        }
        return DcmSCU::handleCGETResponse(presID, response, continueCGETSession);
    }

    OFCondition handleSTORERequest(const T_ASC_PresentationContextID, DcmDataset* incoming, OFBool& continueCGETSession,
                                   Uint16& status) override {
        std::unique_ptr<DcmDataset> owned(incoming);
        status = onStore ? onStore(owned.release()) : Uint16(STATUS_STORE_Refused_OutOfResources);
        if (keepGoing && !keepGoing()) continueCGETSession = OFFalse;
        return EC_Normal;
    }

private:
    PacsNode node_;
    DimseSettings settings_;
    bool cancelSent_ = false;
};

// Writes each received instance as OUT/SOP_INSTANCE_UID.dcm, atomically, made durable in batches
// (core/output_set.h AtomicFileBatch: one file-system flush per 64 instances instead of a journal
// commit each); returns the C-STORE status. finish() puts the last batch in place.
struct InstanceWriter {
    fs::path dir;
    std::mutex mutex;
    std::vector<fs::path> files;  // in place
    std::string firstError;
    size_t received = 0;          // written, in place or in the batch
    AtomicFileBatch batch;

    explicit InstanceWriter(fs::path d) : dir(std::move(d)) {}

    // Takes ownership of `incoming`.
    Uint16 store(DcmDataset* incoming) {
        if (!incoming) return STATUS_STORE_Error_CannotUnderstand;
        const std::string uid = text(incoming, DCM_SOPInstanceUID);
        if (!isUid(uid)) {
            delete incoming;
            remember("an instance with SOP Instance UID '" + uid + "' was refused: not a UID");
            return STATUS_STORE_Error_DataSetDoesNotMatchSOPClass;
        }
        const E_TransferSyntax xfer = incoming->getOriginalXfer();
        DcmFileFormat ff(incoming, OFFalse);  // takes ownership
        const fs::path file = instancePath(dir, uid);
        try {
            auto part = std::make_unique<AtomicFile>(file);
            encodeDicomFile(ff, xfer == EXS_Unknown ? EXS_LittleEndianExplicit : xfer, *part, file.string());
            const std::lock_guard lock(mutex);
            take(batch.add(std::move(part), file));
            ++received;
        } catch (const std::exception& e) {
            remember(e.what());
            return STATUS_STORE_Refused_OutOfResources;
        }
        return STATUS_Success;
    }
    void finish() {
        const std::lock_guard lock(mutex);
        take(batch.commit());
    }
    void take(AtomicFileBatch::Committed&& c) {  // under the lock
        files.insert(files.end(), c.files.begin(), c.files.end());
        if (!c.errors.empty() && firstError.empty()) firstError = c.errors.front();
    }
    void remember(const std::string& e) {
        const std::lock_guard lock(mutex);
        if (firstError.empty()) firstError = e;
    }
    size_t count() {
        const std::lock_guard lock(mutex);
        return received;
    }
};

void addStorageContexts(Scu& scu, T_ASC_SC_ROLE role) {
    for (const auto& sop : kImageStorage) {
        scu.add(sop, kUncompressed, role);
        for (const auto& ts : kCompressed) scu.add(sop, {ts}, role);
    }
}

std::unique_ptr<DcmDataset> keys(const char* level) {
    auto ds = std::make_unique<DcmDataset>();
    ds->putAndInsertString(DCM_QueryRetrieveLevel, level);
    ds->putAndInsertString(DCM_SpecificCharacterSet, "ISO_IR 192");
    return ds;
}

void put(DcmDataset& ds, const DcmTagKey& tag, const std::string& value) { ds.putAndInsertString(tag, value.c_str()); }

// Runs one C-FIND on an open association, calling `each` for every match (false: cancel).
void runFind(Scu& scu, DcmDataset& query, const std::function<bool(DcmDataset&)>& each) {
    const T_ASC_PresentationContextID id = scu.context(UID_FINDStudyRootQueryRetrieveInformationModel, "C-FIND (Study Root)");
    scu.onMatch = [&](DcmDataset& ds) {
        ds.convertToUTF8();  // the answer's SpecificCharacterSet, decoded where DCMTK can; else kept as sent
        return each(ds);
    };
    const OFCondition c = scu.sendFINDRequest(id, &query, nullptr);
    scu.onMatch = nullptr;
    if (c.bad()) scu.failTransfer("C-FIND", c);
    if (scu.lastStatus != STATUS_Success && scu.lastStatus != STATUS_FIND_Cancel_MatchingTerminatedDueToCancelRequest)
        throw InputError("the C-FIND failed with status " + statusText(scu.lastStatus) + " (" +
                         DU_cfindStatusString(scu.lastStatus) + ")");
}

std::vector<SeriesMatch> findSeries(Scu& scu, const std::string& studyUid, const std::string& modality) {
    auto q = keys("SERIES");
    put(*q, DCM_StudyInstanceUID, studyUid);
    put(*q, DCM_SeriesInstanceUID, "");
    put(*q, DCM_Modality, modality);
    put(*q, DCM_SeriesDescription, "");
    put(*q, DCM_SeriesNumber, "");
    put(*q, DCM_NumberOfSeriesRelatedInstances, "");
    std::vector<SeriesMatch> out;
    runFind(scu, *q, [&](DcmDataset& ds) {
        SeriesMatch m;
        m.seriesInstanceUid = text(&ds, DCM_SeriesInstanceUID);
        m.modality = text(&ds, DCM_Modality);
        m.seriesDescription = text(&ds, DCM_SeriesDescription);
        m.seriesNumber = number(&ds, DCM_SeriesNumber);
        m.instances = number(&ds, DCM_NumberOfSeriesRelatedInstances);
        if (!m.seriesInstanceUid.empty()) out.push_back(std::move(m));
        return true;
    });
    sortSeries(out);
    return out;
}

std::vector<std::string> findInstances(Scu& scu, const std::string& studyUid, const std::string& seriesUid) {
    auto q = keys("IMAGE");
    put(*q, DCM_StudyInstanceUID, studyUid);
    put(*q, DCM_SeriesInstanceUID, seriesUid);
    put(*q, DCM_SOPInstanceUID, "");
    std::vector<std::string> out;
    runFind(scu, *q, [&](DcmDataset& ds) {
        if (std::string uid = text(&ds, DCM_SOPInstanceUID); !uid.empty()) out.push_back(std::move(uid));
        return true;
    });
    return out;
}

// The instances of a study (or of one series of it) the archive holds, by series.
std::map<std::string, std::vector<std::string>> listInstances(Scu& scu, const std::string& studyUid, const std::string& seriesUid) {
    std::map<std::string, std::vector<std::string>> out;
    if (!seriesUid.empty())
        out[seriesUid] = findInstances(scu, studyUid, seriesUid);
    else
        for (const SeriesMatch& s : findSeries(scu, studyUid, ""))
            out[s.seriesInstanceUid] = findInstances(scu, studyUid, s.seriesInstanceUid);
    return out;
}

struct RetrievePlan {
    RetrieveResult result;
    std::set<std::string> wanted;
    // The identifiers to retrieve: one for the whole study or series when nothing is there yet,
    // else IMAGE level with the missing instances' UIDs as a list (PS3.4 C.2.2.2.2), in chunks.
    std::vector<std::unique_ptr<DcmDataset>> requests;
};

// The identifier of a whole study or series.
std::unique_ptr<DcmDataset> wholeRequest(const std::string& studyUid, const std::string& seriesUid) {
    auto q = keys(seriesUid.empty() ? "STUDY" : "SERIES");
    put(*q, DCM_StudyInstanceUID, studyUid);
    if (!seriesUid.empty()) put(*q, DCM_SeriesInstanceUID, seriesUid);
    return q;
}

RetrievePlan planRetrieve(Scu& scu, const std::string& studyUid, const std::string& seriesUid, const fs::path& outDir) {
    RetrievePlan plan;
    const auto bySeries = listInstances(scu, studyUid, seriesUid);
    std::map<std::string, std::vector<std::string>> missing;
    for (const auto& [series, uids] : bySeries)
        for (const std::string& uid : uids) {
            if (!isUid(uid)) throw InputError("the archive listed an instance whose SOP Instance UID '" + uid + "' is not a UID");
            ++plan.result.expected;
            std::error_code ec;
            if (fs::is_regular_file(instancePath(outDir, uid), ec))
                ++plan.result.present;
            else {
                missing[series].push_back(uid);
                plan.wanted.insert(uid);
            }
        }
    if (plan.wanted.empty()) return plan;
    if (plan.result.present == 0) {
        plan.requests.push_back(wholeRequest(studyUid, seriesUid));
        return plan;
    }
    constexpr size_t kChunk = 256;  // a UID list of 256 × 65 bytes stays far below any PDU limit
    for (const auto& [series, uids] : missing)
        for (size_t i = 0; i < uids.size(); i += kChunk) {
            std::string list;
            for (size_t k = i; k < std::min(uids.size(), i + kChunk); ++k) list += (list.empty() ? "" : "\\") + uids[k];
            auto q = keys("IMAGE");
            put(*q, DCM_StudyInstanceUID, studyUid);
            put(*q, DCM_SeriesInstanceUID, series);
            put(*q, DCM_SOPInstanceUID, list);
            plan.requests.push_back(std::move(q));
        }
    return plan;
}

// What a retrieve must end with: every instance the archive listed is in the folder.
void checkComplete(const PacsNode& node, const RetrievePlan& plan, const fs::path& outDir, const std::string& service,
                   Uint16 status, const std::string& writeError) {
    std::int64_t missing = 0;
    for (const std::string& uid : plan.wanted) {
        std::error_code ec;
        if (!fs::is_regular_file(instancePath(outDir, uid), ec)) ++missing;
    }
    if (missing == 0) return;
    if (!writeError.empty()) throw OutputError(describe(node) + ": " + service + ": " + writeError);
    throw InputError(describe(node) + ": the " + service + " ended with status " + statusText(status) + " and " +
                     std::to_string(missing) + " of " + std::to_string(plan.result.expected) +
                     " instances missing (what arrived is kept; run it again to fetch the rest)");
}

// Checks the UIDs and makes the folder before anything goes over the network.
void checkRetrieveArguments(const std::string& studyUid, const std::string& seriesUid, const fs::path& outDir) {
    checkUid(studyUid, "study instance UID");
    if (!seriesUid.empty()) checkUid(seriesUid, "series instance UID");
    createInstanceFolder(outDir);
}

// Opens the association of a retrieve (C-FIND to list the instances, and the retrieve's own
// information model) and plans what to ask for.
// information model) and plans what to ask for. With `listFirst` false (a C-GET into a folder that
// holds no instance yet) the whole study or series is asked for at once, and its own responses
// count what was expected: listing a 1024-instance series first cost 0.35-0.45 s of a 1.15 s C-GET.
RetrievePlan openRetrieve(Scu& scu, const std::string& retrieveModel, const std::string& studyUid, const std::string& seriesUid,
                          const fs::path& outDir, bool listFirst = true) {
    scu.add(UID_FINDStudyRootQueryRetrieveInformationModel, kUncompressed);
    scu.add(retrieveModel, kUncompressed);
    scu.connect();
    if (listFirst) return planRetrieve(scu, studyUid, seriesUid, outDir);
    RetrievePlan plan;
    plan.requests.push_back(wholeRequest(studyUid, seriesUid));
    return plan;
}

// hdrvr's C-STORE SCP for a C-MOVE: listens from construction (so the archive finds the port open
// as soon as the move is asked for) and accepts associations on a thread of its own until stopped.
class StoreScp : public DcmSCP {
public:
    StoreScp(const DimseSettings& s, InstanceWriter& writer, std::function<bool()> keepGoing)
        : writer_(writer), keepGoing_(std::move(keepGoing)) {
        DcmSCPConfig& c = getConfig();
        c.setAETitle(s.callingAeTitle.c_str());
        c.setPort(static_cast<Uint16>(s.scpPort));
        c.setConnectionBlockingMode(DUL_NOBLOCK);
        c.setConnectionTimeout(1);  // how often the accept loop looks at the stop flag
        c.setACSETimeout(static_cast<Uint32>(seconds(s.timeouts.acse_s)));
        c.setDIMSEBlockingMode(DIMSE_NONBLOCKING);
        c.setDIMSETimeout(static_cast<Uint32>(seconds(s.timeouts.dimse_s)));
        c.setHostLookupEnabled(OFFalse);
        c.setMaxReceivePDULength(ASC_MAXIMUMPDUSIZE);
        // Uncompressed first here: hdrvr is the acceptor, and its preference decides.
        std::vector<std::string> all = kUncompressed;
        all.insert(all.end(), kCompressed.begin(), kCompressed.end());
        for (const auto& sop : kImageStorage) c.addPresentationContext(sop.c_str(), ofList(all));
        c.addPresentationContext(UID_VerificationSOPClass, ofList(kUncompressed));
        const OFCondition o = openListenPort();
        if (o.bad())
            throw NetworkError("hdrvr's C-STORE SCP cannot listen on port " + std::to_string(s.scpPort) +
                               " (scp_port, --scp-port): " + o.text());
        thread_ = std::thread([this] { acceptAssociations(); });
    }
    ~StoreScp() override {
        stop_ = true;
        if (thread_.joinable()) thread_.join();
    }
    StoreScp(const StoreScp&) = delete;
    StoreScp& operator=(const StoreScp&) = delete;

protected:
    OFCondition handleIncomingCommand(T_DIMSE_Message* msg, const DcmPresentationContextInfo& info) override {
        if (msg->CommandField != DIMSE_C_STORE_RQ) return DcmSCP::handleIncomingCommand(msg, info);
        T_DIMSE_C_StoreRQ& req = msg->msg.CStoreRQ;
        DcmDataset* ds = nullptr;
        const OFCondition c = receiveSTORERequest(req, info.presentationContextID, ds);
        if (c.bad()) {
            delete ds;
            return c;
        }
        Uint16 status = STATUS_STORE_Refused_OutOfResources;
        if (keepGoing_())
            status = writer_.store(ds);
        else
            delete ds;
        return sendSTOREResponse(info.presentationContextID, req, status);
    }
    OFBool stopAfterConnectionTimeout() override { return stop_.load(); }
    OFBool stopAfterCurrentAssociation() override { return stop_.load(); }

private:
    InstanceWriter& writer_;
    std::function<bool()> keepGoing_;
    std::atomic<bool> stop_{false};
    std::thread thread_;
};

class MoveScu : public Scu {
public:
    using Scu::Scu;
    std::function<bool()> keepGoing;

protected:
    OFCondition handleMOVEResponse(const T_ASC_PresentationContextID presID, RetrieveResponse* response,
                                   OFBool& waitForNextResponse) override {
        if (response) {
            lastStatus = response->m_status;
            failedSubops = response->m_numberOfFailedSubops;
        }
        const OFCondition c = DcmSCU::handleMOVEResponse(presID, response, waitForNextResponse);
        if (waitForNextResponse && !cancelSent_ && keepGoing && !keepGoing()) {
            cancelSent_ = true;
            sendCANCELRequest(presID);
        }
        return c;
    }

private:
    bool cancelSent_ = false;
};

}  // namespace

void echo(const PacsNode& node, const DimseSettings& settings) {
    if (!node.isDimse()) return dicomweb::echo(node, settings.timeouts);
    Scu scu(node, settings);
    scu.add(UID_VerificationSOPClass, kUncompressed);
    scu.connect();
    const OFCondition c = scu.sendECHORequest(0);
    if (c.bad()) scu.failTransfer("C-ECHO", c);
    scu.release();
}

FindResult findStudies(const PacsNode& node, const DimseSettings& settings, const StudyQuery& query, bool withSeries,
                       size_t maxStudies) {
    if (!node.isDimse()) return dicomweb::findStudies(node, settings.timeouts, query, withSeries, maxStudies);
    if (!query.studyInstanceUid.empty()) checkUid(query.studyInstanceUid, "study instance UID");
    const std::string date = studyDateKey(query);
    Scu scu(node, settings);
    scu.add(UID_FINDStudyRootQueryRetrieveInformationModel, kUncompressed);
    scu.connect();
    auto q = keys("STUDY");
    put(*q, DCM_StudyInstanceUID, query.studyInstanceUid);
    put(*q, DCM_StudyDate, date);
    put(*q, DCM_StudyTime, "");
    put(*q, DCM_AccessionNumber, query.accessionNumber);
    put(*q, DCM_PatientName, query.patientName);
    put(*q, DCM_PatientID, query.patientId);
    put(*q, DCM_StudyDescription, query.studyDescription);
    put(*q, DCM_ModalitiesInStudy, query.modality);
    put(*q, DCM_NumberOfStudyRelatedInstances, "");
    FindResult out;
    runFind(scu, *q, [&](DcmDataset& ds) {
        if (out.studies.size() >= maxStudies) {
            out.truncated = true;
            return false;
        }
        StudyMatch m;
        m.studyInstanceUid = text(&ds, DCM_StudyInstanceUID);
        m.studyDate = text(&ds, DCM_StudyDate);
        m.studyDescription = text(&ds, DCM_StudyDescription);
        m.accessionNumber = text(&ds, DCM_AccessionNumber);
        m.modalitiesInStudy = text(&ds, DCM_ModalitiesInStudy);
        m.patientId = text(&ds, DCM_PatientID);
        m.patientName = text(&ds, DCM_PatientName);
        m.instances = number(&ds, DCM_NumberOfStudyRelatedInstances);
        if (!m.studyInstanceUid.empty()) out.studies.push_back(std::move(m));
        return true;
    });
    sortStudies(out.studies);
    if (withSeries)
        for (StudyMatch& s : out.studies) s.series = findSeries(scu, s.studyInstanceUid, query.modality);
    scu.release();
    return out;
}

RetrieveResult getStudy(const PacsNode& node, const DimseSettings& settings, const std::string& studyUid,
                        const std::string& seriesUid, const fs::path& outDir, const ProgressCallback& progress) {
    if (!node.isDimse()) return dicomweb::retrieve(node, settings.timeouts, studyUid, seriesUid, outDir, progress);
    checkRetrieveArguments(studyUid, seriesUid, outDir);
    Scu scu(node, settings);
    addStorageContexts(scu, ASC_SC_ROLE_SCP);  // C-GET: the archive's C-STORE sub-operations come to us
    const bool listFirst = holdsInstances(outDir);
    RetrievePlan plan = openRetrieve(scu, UID_GETStudyRootQueryRetrieveInformationModel, studyUid, seriesUid, outDir, listFirst);
    RetrieveResult& result = plan.result;
    InstanceWriter writer(outDir);
    bool cancelled = false;
    const auto report = [&] {
        if (!listFirst) result.expected = std::max(result.expected, scu.subops);
        return !progress || progress("retrieve", result.present + static_cast<std::int64_t>(writer.count()), result.expected, "instances");
    };
    scu.onStore = [&](DcmDataset* ds) { return writer.store(ds); };
    scu.keepGoing = [&] { return (cancelled = cancelled || !report()) == false; };
    if (!report()) throw Cancelled();
    const T_ASC_PresentationContextID id = scu.context(UID_GETStudyRootQueryRetrieveInformationModel, "C-GET (Study Root)");
    for (auto& request : plan.requests) {
        const OFCondition c = scu.sendCGETRequest(id, request.get(), nullptr);
        if (cancelled) throw Cancelled();  // the Scu's destructor aborts the association
        if (c.bad()) scu.failTransfer("C-GET", c);
        result.failed += scu.failedSubops;
    }
    scu.release();
    writer.finish();
    result.files = writer.files;
    result.received = static_cast<std::int64_t>(writer.files.size());
    if (listFirst) {
        checkComplete(node, plan, outDir, "C-GET", scu.lastStatus, writer.firstError);
        return result;
    }
    // Unlisted: complete when the archive reports every sub-operation completed and each came.
    result.expected = std::max(scu.subops, result.received);
    const std::int64_t missing = result.expected - result.received;
    if (missing == 0 && scu.lastStatus == STATUS_Success) return result;
    if (!writer.firstError.empty()) throw OutputError(describe(node) + ": C-GET: " + writer.firstError);
    throw InputError(describe(node) + ": the C-GET ended with status " + statusText(scu.lastStatus) + " and " + std::to_string(missing) +
                     " of " + std::to_string(result.expected) +
                     " instances missing (what arrived is kept; run it again to fetch the rest)");
}

RetrieveResult moveStudy(const PacsNode& node, const DimseSettings& settings, const std::string& studyUid,
                         const std::string& seriesUid, const fs::path& outDir, const ProgressCallback& progress) {
    if (!node.isDimse())
        throw InputError(describe(node) + " is a DICOMweb node (" + node.url + "): C-MOVE is DIMSE only; retrieve it with get (WADO-RS)");
    // The archive's C-STORE sub-operations would come to hdrvr's SCP, which takes no TLS: the
    // instances would cross the network in clear.
    if (node.tls)
        throw InputError(describe(node) + " is reached over TLS, and hdrvr's C-STORE SCP for C-MOVE takes none: retrieve it with get (C-GET, over the same TLS association)");
    checkRetrieveArguments(studyUid, seriesUid, outDir);
    MoveScu scu(node, settings);
    RetrievePlan plan = openRetrieve(scu, UID_MOVEStudyRootQueryRetrieveInformationModel, studyUid, seriesUid, outDir);
    RetrieveResult& result = plan.result;
    InstanceWriter writer(outDir);
    std::atomic<bool> cancelled{false};
    std::mutex progressMutex;
    const auto keepGoing = [&] {
        if (cancelled) return false;
        const std::lock_guard lock(progressMutex);
        if (progress && !progress("retrieve", result.present + static_cast<std::int64_t>(writer.count()), result.expected, "instances"))
            cancelled = true;
        return !cancelled.load();
    };
    if (!keepGoing()) throw Cancelled();
    {
        StoreScp scp(settings, writer, keepGoing);
        scu.keepGoing = keepGoing;
        const T_ASC_PresentationContextID id = scu.context(UID_MOVEStudyRootQueryRetrieveInformationModel, "C-MOVE (Study Root)");
        for (auto& request : plan.requests) {
            const OFCondition c = scu.sendMOVERequest(id, settings.callingAeTitle.c_str(), request.get(), nullptr);
            if (cancelled) throw Cancelled();
            if (c.bad()) scu.failTransfer("C-MOVE", c);
            result.failed += scu.failedSubops;
            // 0xA801: Move Destination unknown (PS3.4 C.4.2.1.5); Orthanc answers an unknown one with
            // 0xC000 and sends nothing, which reads the same to the user.
            if (scu.lastStatus == 0xA801 || (scu.lastStatus != STATUS_Success && writer.count() == 0))
                throw InputError(describe(node) + " refused the C-MOVE to '" + settings.callingAeTitle + "' (status " +
                                 statusText(scu.lastStatus) + "): the archive must know hdrvr as a modality, AE title '" +
                                 settings.callingAeTitle + "' at this host, port " + std::to_string(settings.scpPort));
        }
    }  // the SCP stops: every sub-operation was answered before the final C-MOVE response came
    scu.release();
    writer.finish();
    result.files = writer.files;
    result.received = static_cast<std::int64_t>(writer.files.size());
    checkComplete(node, plan, outDir, "C-MOVE", scu.lastStatus, writer.firstError);
    return result;
}

SendResult sendFiles(const PacsNode& node, const DimseSettings& settings, const std::vector<fs::path>& inputs,
                     const ProgressCallback& progress) {
    if (!node.isDimse()) return dicomweb::sendFiles(node, settings.timeouts, inputs, progress);
    SendResult out;
    const std::vector<SendItem> items = collectSendItems(inputs, out);
    std::set<std::pair<std::string, std::string>> kinds;
    for (const SendItem& it : items) kinds.insert({it.sopClass, it.transferSyntax});
    if (kinds.size() > 127)
        throw InputError("the files hold " + std::to_string(kinds.size()) +
                         " kinds of SOP class and transfer syntax; one association carries at most 127: send them in parts");
    Scu scu(node, settings);
    for (const auto& [sop, ts] : kinds) {
        std::vector<std::string> xfers = {ts};
        // An uncompressed instance may go in any uncompressed syntax (DCMTK converts it); a
        // compressed one only as it is (no transcoding here).
        if (std::find(kUncompressed.begin(), kUncompressed.end(), ts) != kUncompressed.end())
            for (const auto& u : kUncompressed)
                if (u != ts) xfers.push_back(u);
        scu.add(sop, xfers);
    }
    scu.connect();
    const auto total = static_cast<std::int64_t>(items.size());
    for (size_t i = 0; i < items.size(); ++i) {
        if (progress && !progress("send", static_cast<std::int64_t>(i), total, "instances")) throw Cancelled();
        const SendItem& it = items[i];
        T_ASC_PresentationContextID id = scu.findPresentationContextID(it.sopClass.c_str(), it.transferSyntax.c_str());
        if (id == 0) id = scu.findAnyPresentationContextID(it.sopClass.c_str(), it.transferSyntax.c_str());
        if (id == 0) {
            ++out.failed;
            out.failures.push_back(it.file.string() + ": the node accepts SOP class " + it.sopClass + " in no transfer syntax hdrvr can send it in (" +
                                   it.transferSyntax + ")");
            continue;
        }
        Uint16 status = 0;
        const OFCondition c = scu.sendSTORERequest(id, OFFilename(it.file.c_str()), nullptr, status);
        if (c.bad()) scu.failTransfer("C-STORE of " + it.file.string(), c);
        // Success, or a warning (0xB000, 0xB007, 0xB006: stored with coercion or elements discarded).
        if (status == STATUS_Success || (status & 0xF000) == 0xB000)
            ++out.sent;
        else {
            ++out.failed;
            out.failures.push_back(it.file.string() + ": refused with status " + statusText(status) + " (" + DU_cstoreStatusString(status) + ")");
        }
    }
    if (progress && !progress("send", total, total, "instances")) throw Cancelled();
    scu.release();
    return out;
}

}  // namespace hdrvr::dicom::net
