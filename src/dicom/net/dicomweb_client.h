#pragma once
// DICOMweb services against one archive node (PS3.18), over HTTP(S) through libcurl: QIDO-RS
// search (studies, their series, a series' instances), WADO-RS retrieve of a study or series, and
// STOW-RS store. The results are those of the DIMSE client (dimse_client.h), and so are the rules:
// the DIMSE entry points (echo, findStudies, getStudy, sendFiles) serve a DICOMweb node through
// these, so the CLI and the viewer treat both kinds of node alike.
//
// Authentication: the node's credentials file (pacs_config.h) holds "USER:PASSWORD" (HTTP basic)
// or "Bearer TOKEN"; the secret is never part of a message. https verifies the server's certificate
// and host name always, against the system's CA store or the node's tls.ca_file.
//
// Errors name the node. Not reachable, no answer within the timeouts (connect: timeouts.connect_s;
// a transfer that stalls, no byte for timeouts.dimse_s), a connection dropped mid-answer, a
// truncated multipart answer, or an HTTP 5xx: NetworkError. HTTP 401/403 ("authentication failed"),
// 404 (no such study or series), another 4xx, and a certificate that does not verify: InputError —
// the node as configured is wrong. A cancel through the progress callback: Cancelled.
//
// Retrieved instances are written as by C-GET: OUT/SOP_INSTANCE_UID.dcm, each exactly the bytes the
// archive sent, streamed to a temporary sibling and renamed into place once its multipart part is
// complete, made durable in batches as C-GET's instances are (a whole study is never held in memory). A retrieve that fails leaves only
// complete instances; run again into the same folder it asks QIDO-RS for the instance list and
// fetches only the missing instances, one WADO-RS request each (the whole series when none of it
// is there yet). Into a folder that holds no instance, each series is asked for whole without a
// list, and complete when as many instances came as the series search counted.
#include "core/progress.h"
#include "dicom/net/dimse_client.h"
#include "dicom/net/pacs_config.h"

#include <filesystem>
#include <string>
#include <vector>

namespace hdrvr::dicom::net::dicomweb {

// A QIDO-RS search for one study (limit=1): the node answers and accepts our credentials.
void echo(const PacsNode& node, const PacsTimeouts& timeouts);

// QIDO-RS /studies with the query's keys (PatientID, PatientName, StudyDate, ModalitiesInStudy,
// AccessionNumber, StudyDescription, StudyInstanceUID), paged with limit/offset; at most
// `maxStudies` kept (truncated set when more matched). With `withSeries`, /studies/UID/series for
// each (only `query.modality`'s series when set).
FindResult findStudies(const PacsNode& node, const PacsTimeouts& timeouts, const StudyQuery& query, bool withSeries,
                       std::size_t maxStudies = 1000);

// WADO-RS of a study, or of one series of it, into `outDir` (created when missing), asking for
// each instance in the transfer syntax the archive holds it in (transfer-syntax=*). Progress:
// stage "retrieve", counting instances.
RetrieveResult retrieve(const PacsNode& node, const PacsTimeouts& timeouts, const std::string& studyUid,
                        const std::string& seriesUid, const std::filesystem::path& outDir, const ProgressCallback& progress = {});

// STOW-RS of `files` (files, or folders searched recursively): one multipart/related POST per batch
// of instances; the archive's answer (FailedSOPSequence, PS3.18 §10.5.3) counts and names the
// instances it refused.
SendResult sendFiles(const PacsNode& node, const PacsTimeouts& timeouts, const std::vector<std::filesystem::path>& files,
                     const ProgressCallback& progress = {});

}  // namespace hdrvr::dicom::net::dicomweb
