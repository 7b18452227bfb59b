#include "dicom/head_phantom.h"

#include "dicom/dicom_file_writer.h"
#include "dicom/series_scanner.h"
#include "dicom/uid.h"
#include "dicom/volume_loader.h"
#include "core/error.h"
#include "core/format_number.h"
#include "core/parallel.h"

#include <dcmtk/config/osconfig.h>
#include <dcmtk/dcmdata/dcdeftag.h>
#include <dcmtk/dcmdata/dcfilefo.h>
#include <dcmtk/dcmdata/dcuid.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <mutex>
#include <unistd.h>

namespace hdrvr::dicom {

namespace {

// A DS value (PS3.5 §6.2: at most 16 characters) with as many significant digits as fit.
std::string dsText(double v) {
    char b[32];
    for (int digits = 15; digits > 1; --digits) {
        std::snprintf(b, sizeof b, "%.*g", digits, v);
        if (std::strlen(b) <= 16) break;
    }
    return b;
}

// PatientPosition defined terms, PS3.3 C.7.3.1.1.2.
constexpr std::array<const char*, 16> kPatientPositions{"HFP",  "HFS",  "HFDR", "HFDL", "FFDR", "FFDL", "FFP",  "FFS",
                                                        "LFP",  "LFS",  "RFP",  "RFS",  "AFDR", "AFDL", "PFDR", "PFDL"};

}  // namespace

std::string headPhantomSeriesDescription(const HeadPhantomSpec& spec) {
    return "HEAD PHANTOM " + formatNumber(spec.slice_mm) + "MM " + std::to_string(spec.columns) + "x" + std::to_string(spec.rows) +
           "x" + std::to_string(spec.slices);
}

void writeHeadPhantom(const std::filesystem::path& dir, const HeadPhantomSpec& spec, const ProgressCallback& progress) {
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec) throw OutputError("head phantom: cannot create folder '" + dir.string() + "': " + ec.message());
    const int nx = spec.columns, ny = spec.rows, nz = spec.slices;
    if (nx <= 0 || ny <= 0 || nz <= 0 || !(spec.pixel_mm > 0) || !(spec.slice_mm > 0))
        throw InputError("head phantom: size " + std::to_string(nx) + "×" + std::to_string(ny) + "×" + std::to_string(nz) +
                    " and spacing must be positive");
    if (std::find(kPatientPositions.begin(), kPatientPositions.end(), spec.patient_position) == kPatientPositions.end()) {
        std::string valid;
        for (const char* p : kPatientPositions) valid += std::string(valid.empty() ? "" : ", ") + p;
        throw InputError("head phantom: patient position '" + spec.patient_position + "' is not a PS3.3 C.7.3.1.1.2 term (" + valid + ")");
    }
    // One study, series and frame of reference per write, one SOP instance per slice (PS3.5 §9.1, §B.2).
    const std::string studyUid = generateUid(), seriesUid = generateUid(), frameUid = generateUid();
    std::vector<std::string> instanceUids(static_cast<size_t>(nz));
    for (auto& u : instanceUids) u = generateUid();
    const WriteTime when = writeTimeUtc();
    const std::string description = headPhantomSeriesDescription(spec), thickness = dsText(spec.slice_mm);
    const double x0 = -(nx - 1) * spec.pixel_mm / 2, y0 = -(ny - 1) * spec.pixel_mm / 2, z0 = -(nz - 1) * spec.slice_mm / 2;
    const std::array<double, 3> row{spec.orientation[0], spec.orientation[1], spec.orientation[2]},
        col{spec.orientation[3], spec.orientation[4], spec.orientation[5]},
        normal{row[1] * col[2] - row[2] * col[1], row[2] * col[0] - row[0] * col[2], row[0] * col[1] - row[1] * col[0]};
    // The voxel's axis-aligned extent in LPS for the partial-volume grid ({pixel, pixel, slice} when axial).
    std::array<double, 3> voxel{};
    for (int a = 0; a < 3; ++a)
        voxel[a] = std::abs(row[a]) * spec.pixel_mm + std::abs(col[a]) * spec.pixel_mm + std::abs(normal[a]) * spec.slice_mm;
    const auto voxelHu = [&](const std::array<double, 3>& p) {
        if (spec.left_marker && std::hypot(p[0] - 40, p[1], p[2] - 30) <= 8) return 3000.0f;
        return headPhantomVoxelHu(p[0], p[1], p[2], voxel);
    };
    std::vector<std::string> errors(static_cast<size_t>(nz));
    std::mutex progressMutex;
    int written = 0;  // under progressMutex
    std::atomic<bool> cancelled{false}, failed{false};
    parallelFor(0, nz, [&](std::ptrdiff_t kb, std::ptrdiff_t ke) {
        std::vector<Uint16> px(static_cast<size_t>(nx) * ny);
        for (std::ptrdiff_t k = kb; k < ke && !cancelled && !failed; ++k) {
            const double z = (z0 + static_cast<double>(k) * spec.slice_mm) * (spec.reverse_stack ? -1 : 1);
            std::array<double, 3> first{};  // centre of voxel (0, 0) of this slice
            for (int a = 0; a < 3; ++a) first[a] = x0 * row[a] + y0 * col[a] + z * normal[a];
            for (int j = 0; j < ny; ++j)
                for (int i = 0; i < nx; ++i) {
                    std::array<double, 3> p{};
                    for (int a = 0; a < 3; ++a) p[a] = first[a] + i * spec.pixel_mm * row[a] + j * spec.pixel_mm * col[a];
                    px[static_cast<size_t>(j) * nx + i] = static_cast<Uint16>(voxelHu(p) + 1024.0f);
                }
            DcmFileFormat ff;
            DcmDataset* ds = ff.getDataset();
            char pos[96], ps[64], iop[128];
            std::snprintf(pos, sizeof pos, "%.4f\\%.4f\\%.4f", first[0], first[1], first[2]);
            std::snprintf(iop, sizeof iop, "%.10g\\%.10g\\%.10g\\%.10g\\%.10g\\%.10g", row[0], row[1], row[2], col[0], col[1],
                          col[2]);
            std::snprintf(ps, sizeof ps, "%.4f\\%.4f", spec.pixel_mm, spec.pixel_mm);
            const int kk = static_cast<int>(k);
            ds->putAndInsertString(DCM_SOPClassUID, UID_CTImageStorage);
            ds->putAndInsertString(DCM_SOPInstanceUID, instanceUids[static_cast<size_t>(k)].c_str());
            ds->putAndInsertString(DCM_StudyInstanceUID, studyUid.c_str());
            ds->putAndInsertString(DCM_SeriesInstanceUID, seriesUid.c_str());
            ds->putAndInsertString(DCM_FrameOfReferenceUID, frameUid.c_str());
            // SOP Common (C.12.1): the dates and times below are UTC.
            ds->putAndInsertString(DCM_TimezoneOffsetFromUTC, "+0000");
            ds->putAndInsertString(DCM_ImageType, "ORIGINAL\\PRIMARY\\AXIAL");
            ds->putAndInsertString(DCM_Modality, "CT");
            ds->putAndInsertString(DCM_Manufacturer, "hdrvr");
            ds->putAndInsertString(DCM_PatientName, "PHANTOM^HEAD");
            ds->putAndInsertString(DCM_PatientID, "HDRVR-PHANTOM");
            // Type 2 attributes are present, empty where a phantom has no value (PS3.5 §7.4.5):
            // Patient (C.7.1.1; sex O, "other"), General Study (C.7.2.1; no order, no referrer),
            // Frame of Reference (C.7.4.1; no anatomical reference point).
            ds->putAndInsertString(DCM_PatientBirthDate, "");
            ds->putAndInsertString(DCM_PatientSex, "O");
            ds->putAndInsertString(DCM_StudyDate, when.date.c_str());
            ds->putAndInsertString(DCM_StudyTime, when.time.c_str());
            ds->putAndInsertString(DCM_SeriesDate, when.date.c_str());
            ds->putAndInsertString(DCM_SeriesTime, when.time.c_str());
            ds->putAndInsertString(DCM_ReferringPhysicianName, "");
            ds->putAndInsertString(DCM_StudyID, "1");
            ds->putAndInsertString(DCM_AccessionNumber, "");
            ds->putAndInsertString(DCM_PositionReferenceIndicator, "");
            ds->putAndInsertString(DCM_StudyDescription, "hdrvr built-in head phantom");
            ds->putAndInsertString(DCM_SeriesDescription, description.c_str());
            // General Series (C.7.3.1): the head is not a paired structure, so Laterality (Type 2C)
            // is not required once BodyPartExamined says what was "scanned".
            ds->putAndInsertString(DCM_BodyPartExamined, "HEAD");
            ds->putAndInsertString(DCM_PatientPosition, spec.patient_position.c_str());
            ds->putAndInsertString(DCM_SeriesNumber, "1");
            ds->putAndInsertString(DCM_InstanceNumber, std::to_string(kk + 1).c_str());
            ds->putAndInsertString(DCM_AcquisitionNumber, "1");
            ds->putAndInsertString(DCM_ImagePositionPatient, pos);
            ds->putAndInsertString(DCM_ImageOrientationPatient, iop);
            ds->putAndInsertString(DCM_PixelSpacing, ps);
            ds->putAndInsertString(DCM_SliceThickness, thickness.c_str());
            ds->putAndInsertString(DCM_KVP, "120");
            ds->putAndInsertUint16(DCM_SamplesPerPixel, 1);
            ds->putAndInsertString(DCM_PhotometricInterpretation, "MONOCHROME2");
            ds->putAndInsertUint16(DCM_Rows, static_cast<Uint16>(ny));
            ds->putAndInsertUint16(DCM_Columns, static_cast<Uint16>(nx));
            ds->putAndInsertUint16(DCM_BitsAllocated, 16);
            ds->putAndInsertUint16(DCM_BitsStored, 12);
            ds->putAndInsertUint16(DCM_HighBit, 11);
            ds->putAndInsertUint16(DCM_PixelRepresentation, 0);
            ds->putAndInsertString(DCM_RescaleIntercept, "-1024");
            ds->putAndInsertString(DCM_RescaleSlope, "1");
            ds->putAndInsertString(DCM_RescaleType, "HU");
            ds->putAndInsertString(DCM_WindowCenter, "40");
            ds->putAndInsertString(DCM_WindowWidth, "400");
            ds->putAndInsertUint16Array(DCM_PixelData, px.data(), static_cast<unsigned long>(px.size()));
            char name[32];
            std::snprintf(name, sizeof name, "CT%04d.dcm", kk + 1);
            const auto file = dir / name;
            try {
                writeDicomFileAtomically(ff, EXS_LittleEndianExplicit, file);
            } catch (const Error& e) {
                errors[static_cast<size_t>(k)] = e.what();
                failed = true;  // the first error ends the writing: the others would follow it
            }
            if (progress) {
                std::lock_guard lock(progressMutex);
                if (!progress("write", ++written, nz, "slices")) cancelled = true;
            }
        }
    });
    for (const auto& e : errors)
        if (!e.empty()) throw OutputError(e);
    if (cancelled) throw Cancelled();
}

Volume loadDefaultPhantom(const HeadPhantomSpec& spec, const ProgressCallback& progress) {
    static std::atomic<int> counter{0};
    const auto dir = std::filesystem::temp_directory_path() /
                     ("hdrvr-phantom-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
    struct Cleanup {
        std::filesystem::path p;
        ~Cleanup() {
            std::error_code ec;
            std::filesystem::remove_all(p, ec);
        }
    } cleanup{dir};
    writeHeadPhantom(dir, spec, progress);
    const ScanReport scan = scanSeries(dir, progress);
    if (scan.series.size() != 1) throw Error("head phantom: read back " + std::to_string(scan.series.size()) + " series, expected 1");
    LoadOptions lo;
    lo.progress = progress;
    return loadSeries(scan.series.front(), lo).volume;
}

}  // namespace hdrvr::dicom
