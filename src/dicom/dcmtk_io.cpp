// DCMTK 3.6.7: DcmFileFormat::loadFile with a small maxReadLength leaves big values (PixelData
// fragments) on disk, so a header read costs a few KiB of I/O per file.
#include "dicom/dcmtk_io.h"

#include "dicom/jpeg2000_decoder.h"
#include "core/error.h"
#include "core/utf8.h"

#include <dcmtk/config/osconfig.h>
#include <dcmtk/dcmdata/dcdeftag.h>
#include <dcmtk/dcmdata/dcdicdir.h>
#include <dcmtk/dcmdata/dcfilefo.h>
#include <dcmtk/dcmdata/dcmetinf.h>
#include <dcmtk/dcmdata/dcuid.h>
#include <dcmtk/dcmdata/dcpixel.h>
#include <dcmtk/dcmdata/dcpixseq.h>
#include <dcmtk/dcmdata/dcpxitem.h>
#include <dcmtk/dcmdata/dcrledrg.h>
#include <dcmtk/dcmdata/dcxfer.h>
#include <dcmtk/dcmjpeg/djdecode.h>
#include <dcmtk/dcmjpls/djdecode.h>
#include <dcmtk/oflog/oflog.h>

#include <cmath>
#include <iconv.h>
#include <optional>
#include <cstring>
#include <mutex>

namespace hdrvr::dicom {

namespace {

constexpr Uint32 kHeaderMaxRead = 4096;

void quietDcmtk() {
    // DCMTK logs parse problems to stderr by default; library code never prints (STYLE.md §5).
    OFLog::configure(OFLogger::FATAL_LOG_LEVEL);
}

// Elements some writers store as UN (gdcmconv does this for whole datasets): their value bytes are
// the element's text (or binary, for US/SS/UL/SL) as the dictionary VR would encode them.
std::optional<std::string> unknownVrBytes(DcmElement* e) {
    if (!e || e->getVR() != EVR_UN) return std::nullopt;
    Uint8* p = nullptr;
    if (e->getLength() == 0) return std::string();
    if (e->getUint8Array(p).bad() || !p) return std::nullopt;
    return std::string(reinterpret_cast<const char*>(p), e->getLength());
}

std::string trimText(std::string s) {
    while (!s.empty() && (s.back() == ' ' || s.back() == '\0')) s.pop_back();
    while (!s.empty() && s.front() == ' ') s.erase(s.begin());
    return s;
}

std::string str(DcmItem* item, const DcmTagKey& key) {
    if (!item) return {};
    DcmElement* e = nullptr;
    if (item->findAndGetElement(key, e).good())
        if (const auto raw = unknownVrBytes(e)) return validUtf8(trimText(*raw));
    OFString s;
    // Text is UTF-8 after decodeText(); what could not be decoded keeps no invalid byte.
    if (item->findAndGetOFStringArray(key, s).good()) return validUtf8(std::string(s.c_str(), s.length()));
    return {};
}

// Text attributes converted from the declared SpecificCharacterSet to UTF-8 (PS3.5 §6.1; Latin-1,
// UTF-8, GB18030 and the ISO 2022 sets of Japan, Korea and China, through DCMTK and iconv). Returns
// a warning where the set is unknown or a value does not decode; the text is then read as it is,
// with the bytes that are not UTF-8 replaced.
std::optional<std::string> iconvToUtf8(const std::string& bytes, const char* from) {
    iconv_t cd = ::iconv_open("UTF-8", from);
    if (cd == reinterpret_cast<iconv_t>(-1)) return std::nullopt;
    std::string out(bytes.size() * 4 + 16, '\0');
    char* in = const_cast<char*>(bytes.data());
    char* o = out.data();
    size_t inLeft = bytes.size(), outLeft = out.size();
    const bool ok = ::iconv(cd, &in, &inLeft, &o, &outLeft) != static_cast<size_t>(-1) &&
                    ::iconv(cd, nullptr, nullptr, &o, &outLeft) != static_cast<size_t>(-1);
    ::iconv_close(cd);
    if (!ok) return std::nullopt;
    out.resize(out.size() - outLeft);
    return out;
}

// Japanese DICOM text: 7-bit runs with ISO 2022 escapes (JIS X 0201 Roman, JIS X 0208, JIS X 0212)
// decoded by glibc's ISO-2022-JP-2, and, where value 1 of SpecificCharacterSet is ISO 2022 IR 13,
// half-width katakana as single bytes 0xA1…0xDF in G1 (JIS X 0201: U+FF61 + byte − 0xA1). A run
// after a katakana byte starts again with the last designation, as the ISO 2022 state carries on.
std::optional<std::string> japaneseToUtf8(const std::string& raw) {
    std::string out, run, designation;
    const auto flush = [&]() {
        if (run.empty()) return true;
        const auto text = iconvToUtf8(run, "ISO-2022-JP-2");
        if (!text) return false;
        out += *text;
        run = designation;
        return true;
    };
    for (size_t i = 0; i < raw.size(); ++i) {
        const auto c = static_cast<unsigned char>(raw[i]);
        if (c == 0x1B) {
            size_t e = i + 1;
            while (e < raw.size() && raw[e] >= 0x20 && raw[e] <= 0x2F) ++e;  // intermediate bytes, then the final one
            if (e >= raw.size()) return std::nullopt;
            designation = raw.substr(i, e - i + 1);
            run += designation;
            i = e;
        } else if (c >= 0xA1 && c <= 0xDF) {
            if (!flush()) return std::nullopt;
            const unsigned cp = 0xFF61 + (c - 0xA1);
            out += static_cast<char>(0xE0 | (cp >> 12));
            out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
            out += static_cast<char>(0x80 | (cp & 0x3F));
        } else if (c >= 0x80) {
            return std::nullopt;
        } else {
            run += static_cast<char>(c);
        }
    }
    if (!flush()) return std::nullopt;
    return out;
}

// Debian's DCMTK converts through glibc's iconv, which has no tables for JIS X 0208 and 0212 on
// their own (ISO-IR-87, ISO-IR-159), so DCMTK cannot open them. glibc's ISO-2022-JP-2 decoder reads
// the same escape sequences (ESC $ B, ESC $ ( D, ESC ( B, ESC ( J; PS3.3 C.12.1.1.2), so Japanese
// text is decoded through it, value by value. False where a value does not decode.
bool decodeJapaneseIso2022(DcmDataset* ds) {
    bool all = true;
    for (unsigned long i = 0; i < ds->card(); ++i) {
        DcmElement* e = ds->getElement(i);
        const DcmEVR vr = e ? e->getVR() : EVR_UNKNOWN;
        if (vr != EVR_PN && vr != EVR_LO && vr != EVR_SH && vr != EVR_ST && vr != EVR_LT && vr != EVR_UT && vr != EVR_UC) continue;
        OFString raw;
        if (e->getOFStringArray(raw).bad() || raw.empty()) continue;
        const auto utf8 = japaneseToUtf8(std::string(raw.c_str(), raw.length()));
        if (utf8) e->putString(utf8->c_str());
        else all = false;
    }
    ds->putAndInsertString(DCM_SpecificCharacterSet, "ISO_IR 192");
    return all;
}

std::string decodeText(DcmDataset* ds) {
    OFString charset;
    if (ds->findAndGetOFStringArray(DCM_SpecificCharacterSet, charset).bad() || charset.empty()) return {};
    const OFCondition c = ds->convertToUTF8();
    if (c.good()) return {};
    const std::string set(charset.c_str(), charset.length());
    const bool japanese = set.find("ISO 2022 IR 87") != std::string::npos || set.find("ISO 2022 IR 159") != std::string::npos;
    if (japanese && decodeJapaneseIso2022(ds)) return {};
    return "SpecificCharacterSet '" + printableText(std::string(charset.c_str(), charset.length())) +
           "' could not be decoded (" + c.text() + "); text attributes are shown with undecodable bytes replaced";
}

std::vector<std::string> splitValues(const std::string& text) {
    std::vector<std::string> v;
    size_t b = 0;
    while (b <= text.size()) {
        const size_t e = std::min(text.find('\\', b), text.size());
        v.push_back(trimText(text.substr(b, e - b)));
        b = e + 1;
    }
    return v;
}

std::string tagName(const DcmTagKey& key) {
    DcmTag t(key);
    char buf[32];
    std::snprintf(buf, sizeof buf, "(%04X,%04X)", key.getGroup(), key.getElement());
    return std::string(t.getTagName()) + " " + buf;
}

// An integer attribute that may have been written with a wrong VR: US/SS/IS/… or text.
std::optional<long> integer(DcmItem* item, const DcmTagKey& key, FrameHeader* h) {
    if (!item) return std::nullopt;
    DcmElement* e = nullptr;
    if (item->findAndGetElement(key, e).bad() || !e || e->getLength() == 0) return std::nullopt;
    if (const auto raw = unknownVrBytes(e)) {
        const DcmEVR dict = DcmTag(key).getEVR();
        const auto* b = reinterpret_cast<const unsigned char*>(raw->data());
        if ((dict == EVR_US || dict == EVR_SS) && raw->size() >= 2) {
            const unsigned v = b[0] | (b[1] << 8);
            return dict == EVR_SS ? static_cast<long>(static_cast<int16_t>(v)) : static_cast<long>(v);
        }
        if ((dict == EVR_UL || dict == EVR_SL) && raw->size() >= 4) {
            const uint32_t v = b[0] | (b[1] << 8) | (b[2] << 16) | (static_cast<uint32_t>(b[3]) << 24);
            return dict == EVR_SL ? static_cast<long>(static_cast<int32_t>(v)) : static_cast<long>(v);
        }
        const std::string t = trimText(*raw);
        char* end = nullptr;
        const long v = std::strtol(t.c_str(), &end, 10);
        if (end != t.c_str()) return v;
        if (h) h->warnings.push_back(tagName(key) + " has VR UN and no integer value");
        return std::nullopt;
    }
    Uint16 u16;
    Sint16 s16;
    Uint32 u32;
    Sint32 s32;
    if (e->getUint16(u16).good()) return u16;
    if (e->getSint16(s16).good()) return s16;
    if (e->getUint32(u32).good()) return static_cast<long>(u32);
    if (e->getSint32(s32).good()) return s32;
    OFString s;
    if (e->getOFString(s, 0).good()) {
        char* end = nullptr;
        const long v = std::strtol(s.c_str(), &end, 10);
        if (end != s.c_str()) return v;
    }
    if (h) h->warnings.push_back(tagName(key) + " has VR " + DcmVR(e->getVR()).getVRName() + " and no integer value");
    return std::nullopt;
}

// Decimal string values; NaN/Inf or text that does not parse makes the whole attribute absent.
template <size_t N>
std::optional<std::array<double, N>> decimals(DcmItem* item, const DcmTagKey& key, FrameHeader* h) {
    if (!item) return std::nullopt;
    DcmElement* e = nullptr;
    if (item->findAndGetElement(key, e).bad() || !e || e->getLength() == 0) return std::nullopt;
    std::array<double, N> v{};
    if (const auto raw = unknownVrBytes(e)) {
        const auto parts = splitValues(*raw);
        if (parts.size() < N) {
            if (h) h->warnings.push_back(tagName(key) + " (VR UN) has " + std::to_string(parts.size()) + " values, expected " + std::to_string(N));
            return std::nullopt;
        }
        for (size_t i = 0; i < N; ++i) {
            char* end = nullptr;
            v[i] = std::strtod(parts[i].c_str(), &end);
            if (end == parts[i].c_str() || !std::isfinite(v[i])) {
                if (h) h->warnings.push_back(tagName(key) + " value '" + parts[i] + "' is not a finite number");
                return std::nullopt;
            }
        }
        return v;
    }
    if (e->getVM() < N) {
        if (h) h->warnings.push_back(tagName(key) + " has " + std::to_string(e->getVM()) + " values, expected " + std::to_string(N));
        return std::nullopt;
    }
    for (size_t i = 0; i < N; ++i) {
        OFString s;
        Float64 f = 0;
        if (e->getFloat64(f, static_cast<unsigned long>(i)).bad()) {
            if (e->getOFString(s, static_cast<unsigned long>(i)).bad()) return std::nullopt;
            char* end = nullptr;
            f = std::strtod(s.c_str(), &end);
            if (end == s.c_str()) {
                if (h) h->warnings.push_back(tagName(key) + " value '" + s.c_str() + "' is not a number");
                return std::nullopt;
            }
        }
        if (!std::isfinite(f)) {
            if (h) h->warnings.push_back(tagName(key) + " value " + std::to_string(i + 1) + " is not finite");
            return std::nullopt;
        }
        v[i] = f;
    }
    return v;
}

// All values of a multi-valued DS/FD attribute; non-finite or unparsable values are left out.
std::vector<double> decimalList(DcmItem* item, const DcmTagKey& key) {
    std::vector<double> v;
    DcmElement* e = nullptr;
    if (!item || item->findAndGetElement(key, e).bad() || !e) return v;
    if (const auto raw = unknownVrBytes(e)) {
        for (const auto& part : splitValues(*raw)) {
            char* end = nullptr;
            const double f = std::strtod(part.c_str(), &end);
            if (end != part.c_str() && std::isfinite(f)) v.push_back(f);
        }
        return v;
    }
    for (unsigned long i = 0; i < e->getVM(); ++i) {
        Float64 f;
        if (e->getFloat64(f, i).good() && std::isfinite(f)) v.push_back(f);
    }
    return v;
}

std::optional<double> decimal(DcmItem* item, const DcmTagKey& key, FrameHeader* h) {
    const auto v = decimals<1>(item, key, h);
    return v ? std::optional<double>((*v)[0]) : std::nullopt;
}

DcmItem* subItem(DcmItem* item, const DcmTagKey& seq, int index = 0) {
    DcmItem* out = nullptr;
    if (item && item->findAndGetSequenceItem(seq, out, index).good()) return out;
    return nullptr;
}

// A functional group's macro item, per-frame first, then shared (PS3.3 C.7.6.16).
DcmItem* functionalGroup(DcmItem* perFrame, DcmItem* shared, const DcmTagKey& macro) {
    if (DcmItem* m = subItem(perFrame, macro)) return m;
    return subItem(shared, macro);
}

// JPEG 2000 through OpenJPEG: split the encapsulated fragments into frames (Basic Offset Table,
// else one fragment per frame, else a new frame at each SOC+SIZ marker) and decode each.
void decodeJpeg2000(DcmDataset* ds, const StoredPixels& px, const std::string& name, std::uint8_t* out) {
    DcmElement* elem = nullptr;
    if (ds->findAndGetElement(DCM_PixelData, elem).bad() || !elem) throw InputError(name + ": no PixelData (7FE0,0010)");
    auto* pd = dynamic_cast<DcmPixelData*>(elem);
    DcmPixelSequence* seq = nullptr;
    if (!pd || pd->getEncapsulatedRepresentation(ds->getOriginalXfer(), nullptr, seq).bad() || !seq || seq->card() < 2)
        throw InputError(name + ": JPEG 2000 PixelData has no fragments");
    struct Fragment { const std::uint8_t* data; size_t size; size_t offset; };
    std::vector<Fragment> fragments;
    size_t offset = 0;
    for (unsigned long i = 1; i < seq->card(); ++i) {
        DcmPixelItem* item = nullptr;
        Uint8* data = nullptr;
        if (seq->getItem(item, i).bad() || !item) continue;
        const size_t len = item->getLength();
        if (len > 0 && (item->getUint8Array(data).bad() || !data)) throw InputError(name + ": JPEG 2000 fragment " + std::to_string(i) + " unreadable");
        fragments.push_back({data, len, offset});
        offset += 8 + len;  // item tag + length + value (PS3.5 A.4)
    }
    std::vector<size_t> starts;  // first fragment of each frame
    DcmPixelItem* bot = nullptr;
    Uint32* table = nullptr;
    const int frames = px.frames;
    if (seq->getItem(bot, 0).good() && bot && bot->getLength() == 4ul * static_cast<unsigned long>(frames) && frames > 1 &&
        bot->getUint32Array(table).good() && table) {
        for (int f = 0; f < frames; ++f) {
            size_t k = 0;
            while (k < fragments.size() && fragments[k].offset < table[f]) ++k;
            starts.push_back(k);
        }
    } else if (static_cast<int>(fragments.size()) == frames) {
        for (int f = 0; f < frames; ++f) starts.push_back(static_cast<size_t>(f));
    } else if (frames == 1) {
        starts.push_back(0);
    } else {
        for (size_t k = 0; k < fragments.size(); ++k)
            if (fragments[k].size >= 4 && fragments[k].data[0] == 0xFF && fragments[k].data[1] == 0x4F && fragments[k].data[2] == 0xFF &&
                fragments[k].data[3] == 0x51)
                starts.push_back(k);
    }
    if (static_cast<int>(starts.size()) != frames)
        throw InputError(name + ": JPEG 2000 PixelData splits into " + std::to_string(starts.size()) + " frames, NumberOfFrames is " +
                         std::to_string(frames));
    const size_t frameBytes = static_cast<size_t>(px.rows) * px.columns * static_cast<size_t>(px.bitsAllocated / 8);
    for (int f = 0; f < frames; ++f) {
        const size_t b = starts[static_cast<size_t>(f)], e = f + 1 < frames ? starts[static_cast<size_t>(f) + 1] : fragments.size();
        std::vector<std::uint8_t> stream;
        for (size_t k = b; k < e; ++k) stream.insert(stream.end(), fragments[k].data, fragments[k].data + fragments[k].size);
        const std::string err =
            decodeJpeg2000Frame(stream.data(), stream.size(), px.rows, px.columns, px.bitsAllocated, out + static_cast<size_t>(f) * frameBytes);
        if (!err.empty()) throw InputError(name + ": frame " + std::to_string(f + 1) + ": " + err);
    }
}

}  // namespace

void registerDecoders() {
    static std::once_flag once;
    std::call_once(once, [] {
        quietDcmtk();
        DJDecoderRegistration::registerCodecs();
        DJLSDecoderRegistration::registerCodecs();
        DcmRLEDecoderRegistration::registerCodecs();
    });
}

HeaderRead readFrameHeaders(const std::filesystem::path& file) {
    registerDecoders();
    HeaderRead out;
    DcmFileFormat ff;
    const OFCondition c = ff.loadFile(file.c_str(), EXS_Unknown, EGL_noChange, kHeaderMaxRead, ERM_autoDetect);
    DcmDataset* ds = ff.getDataset();
    if (c.bad()) {
        // Tell "not DICOM at all" from "DICOM, but broken": a DICM preamble marks the latter.
        char magic[4] = {};
        if (std::FILE* fp = std::fopen(file.c_str(), "rb")) {
            if (std::fseek(fp, 128, SEEK_SET) == 0 && std::fread(magic, 1, 4, fp) == 4 && std::memcmp(magic, "DICM", 4) == 0)
                out.isDicom = true;
            std::fclose(fp);
        }
        out.error = std::string(out.isDicom ? "broken DICOM file: " : "not DICOM (or unreadable): ") + c.text();
        return out;
    }
    const std::string mediaClass = str(ff.getMetaInfo(), DCM_MediaStorageSOPClassUID);
    if (mediaClass == UID_MediaStorageDirectoryStorage || ds->tagExists(DCM_DirectoryRecordSequence)) {
        out.isDicom = true;
        out.isDicomdir = true;
        return out;
    }
    // A file with neither a meta header nor any image/identity attribute is not DICOM even if
    // DCMTK's auto-detection parsed some bytes as elements.
    if (!ds->tagExists(DCM_SOPInstanceUID) && !ds->tagExists(DCM_SeriesInstanceUID) && !ds->tagExists(DCM_PixelData) &&
        !ds->tagExists(DCM_Rows)) {
        out.error = "no DICOM image attributes (SOPInstanceUID, SeriesInstanceUID, Rows, PixelData)";
        return out;
    }
    out.isDicom = true;
    FrameHeader h;
    if (std::string w = decodeText(ds); !w.empty()) h.warnings.push_back(std::move(w));
    h.path = file.string();
    h.sopInstanceUid = str(ds, DCM_SOPInstanceUID);
    h.sopClassUid = str(ds, DCM_SOPClassUID);
    h.studyUid = str(ds, DCM_StudyInstanceUID);
    h.seriesUid = str(ds, DCM_SeriesInstanceUID);
    h.modality = str(ds, DCM_Modality);
    h.description = str(ds, DCM_SeriesDescription);
    h.imageType = str(ds, DCM_ImageType);
    h.patientName = str(ds, DCM_PatientName);
    h.patientId = str(ds, DCM_PatientID);
    h.transferSyntax = DcmXfer(ds->getOriginalXfer()).getXferID();
    h.photometric = str(ds, DCM_PhotometricInterpretation);
    h.seriesNumber = static_cast<int>(integer(ds, DCM_SeriesNumber, nullptr).value_or(0));
    h.instanceNumber = static_cast<int>(integer(ds, DCM_InstanceNumber, nullptr).value_or(0));
    h.acquisitionNumber = static_cast<int>(integer(ds, DCM_AcquisitionNumber, nullptr).value_or(0));
    h.temporalPosition = static_cast<int>(integer(ds, DCM_TemporalPositionIdentifier, nullptr).value_or(0));
    h.rows = static_cast<int>(integer(ds, DCM_Rows, &h).value_or(0));
    h.columns = static_cast<int>(integer(ds, DCM_Columns, &h).value_or(0));
    h.bitsAllocated = static_cast<int>(integer(ds, DCM_BitsAllocated, &h).value_or(0));
    h.bitsStored = static_cast<int>(integer(ds, DCM_BitsStored, &h).value_or(h.bitsAllocated));
    h.highBit = static_cast<int>(integer(ds, DCM_HighBit, &h).value_or(h.bitsStored - 1));
    h.pixelRepresentation = static_cast<int>(integer(ds, DCM_PixelRepresentation, &h).value_or(0));
    h.samplesPerPixel = static_cast<int>(integer(ds, DCM_SamplesPerPixel, &h).value_or(1));
    h.framesInFile = static_cast<int>(integer(ds, DCM_NumberOfFrames, &h).value_or(1));
    if (h.framesInFile > 65536) {
        out.error = "NumberOfFrames " + std::to_string(h.framesInFile) + " is over the 65536 supported";
        return out;
    }
    if (h.framesInFile < 1) {
        h.warnings.push_back("NumberOfFrames " + std::to_string(h.framesInFile) + " is not positive; read as 1");
        h.framesInFile = 1;
    }
    if (const auto pad = integer(ds, DCM_PixelPaddingValue, nullptr)) {
        // US/SS ambiguity: DCMTK reads an SS value through getUint16 as its bit pattern.
        long v = *pad;
        if (h.pixelRepresentation == 1 && v > 32767 && h.bitsAllocated == 16) v -= 65536;
        h.pixelPadding = static_cast<double>(v);
    }
    if (str(ds, DCM_LossyImageCompression) == "01") {
        const std::string ratio = str(ds, DCM_LossyImageCompressionRatio);
        h.warnings.push_back("lossy compressed (LossyImageCompression 01" + (ratio.empty() ? std::string() : ", ratio " + ratio) +
                             "): HU are approximate");
    }
    h.gantryTilt = decimal(ds, DCM_GantryDetectorTilt, &h);
    h.sliceThickness = decimal(ds, DCM_SliceThickness, &h);
    h.position = decimals<3>(ds, DCM_ImagePositionPatient, &h);
    h.orientation = decimals<6>(ds, DCM_ImageOrientationPatient, &h);
    h.pixelSpacing = decimals<2>(ds, DCM_PixelSpacing, &h);
    if (const auto s = decimal(ds, DCM_RescaleSlope, &h)) h.rescaleSlope = *s;
    if (const auto i = decimal(ds, DCM_RescaleIntercept, &h)) h.rescaleIntercept = *i;

    DcmElement* pixel = nullptr;
    if (ds->findAndGetElement(DCM_PixelData, pixel).good() && pixel) {
        h.hasPixelData = true;
        h.encapsulated = DcmXfer(ds->getOriginalXfer()).isEncapsulated();
        if (!h.encapsulated) h.pixelDataBytes = pixel->getLength();
    }
    if (!h.hasPixelData) return out;  // DICOM without pixel data: counted by the caller

    DcmItem* shared = subItem(ds, DCM_SharedFunctionalGroupsSequence);
    DcmItem* firstPerFrame = subItem(ds, DCM_PerFrameFunctionalGroupsSequence);
    const bool enhanced = shared || firstPerFrame;
    const std::vector<double> offsets = decimalList(ds, DCM_GridFrameOffsetVector);
    for (int f = 0; f < h.framesInFile; ++f) {
        FrameHeader fh = h;
        fh.frame = f;
        if (enhanced) {
            DcmItem* perFrame = subItem(ds, DCM_PerFrameFunctionalGroupsSequence, f);
            if (DcmItem* m = functionalGroup(perFrame, shared, DCM_PlanePositionSequence))
                fh.position = decimals<3>(m, DCM_ImagePositionPatient, &fh);
            if (DcmItem* m = functionalGroup(perFrame, shared, DCM_PlaneOrientationSequence))
                fh.orientation = decimals<6>(m, DCM_ImageOrientationPatient, &fh);
            if (DcmItem* m = functionalGroup(perFrame, shared, DCM_PixelMeasuresSequence)) {
                if (auto s = decimals<2>(m, DCM_PixelSpacing, &fh)) fh.pixelSpacing = s;
                if (auto t = decimal(m, DCM_SliceThickness, &fh)) fh.sliceThickness = t;
            }
            if (DcmItem* m = functionalGroup(perFrame, shared, DCM_PixelValueTransformationSequence)) {
                if (const auto s = decimal(m, DCM_RescaleSlope, &fh)) fh.rescaleSlope = *s;
                if (const auto i = decimal(m, DCM_RescaleIntercept, &fh)) fh.rescaleIntercept = *i;
            }
            if (DcmItem* m = functionalGroup(perFrame, shared, DCM_FrameContentSequence)) {
                fh.temporalPosition = static_cast<int>(integer(m, DCM_TemporalPositionIndex, nullptr).value_or(fh.temporalPosition));
            }
        } else if (h.framesInFile > 1 && fh.position && fh.orientation &&
                   offsets.size() == static_cast<size_t>(h.framesInFile)) {
            // RT Dose style: GridFrameOffsetVector along the slice normal (PS3.3 C.8.8.3.2).
            const auto& o = *fh.orientation;
            const std::array<double, 3> n{o[1] * o[5] - o[2] * o[4], o[2] * o[3] - o[0] * o[5], o[0] * o[4] - o[1] * o[3]};
            for (int a = 0; a < 3; ++a) (*fh.position)[a] += offsets[f] * n[a];
        } else if (h.framesInFile > 1) {
            fh.position.reset();  // one position for many frames gives no stacking geometry
        }
        out.frames.push_back(std::move(fh));
    }
    return out;
}

DicomdirFiles readDicomdir(const std::filesystem::path& dicomdir) {
    registerDecoders();
    DicomdirFiles out;
    DcmFileFormat ff;
    if (ff.loadFile(dicomdir.c_str()).bad()) {
        out.refused.push_back(dicomdir.string() + ": DICOMDIR not readable");
        return out;
    }
    DcmSequenceOfItems* seq = nullptr;
    if (ff.getDataset()->findAndGetSequence(DCM_DirectoryRecordSequence, seq).bad() || !seq) return out;
    const auto root = std::filesystem::weakly_canonical(std::filesystem::absolute(dicomdir).parent_path());
    for (unsigned long i = 0; i < seq->card(); ++i) {
        DcmItem* rec = seq->getItem(i);
        OFString id;
        if (!rec || rec->findAndGetOFStringArray(DCM_ReferencedFileID, id).bad() || id.empty()) continue;
        std::string rel(id.c_str());
        for (char& ch : rel)
            if (ch == '\\') ch = '/';
        const std::filesystem::path p(rel);
        bool climbs = false;
        for (const auto& part : p)
            if (part == "..") climbs = true;
        if (p.is_absolute() || rel.front() == '/' || climbs) {
            out.refused.push_back(std::string("DICOMDIR ReferencedFileID '") + id.c_str() +
                                  "' points outside the media root (absolute or '..'); refused");
            continue;
        }
        auto full = root / p;
        if (!std::filesystem::exists(full)) {
            // ISO 9660 media often upper-case names; try the lower-case spelling too.
            std::string lower = rel;
            for (char& ch : lower) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
            if (std::filesystem::exists(root / lower)) full = root / lower;
        }
        out.files.push_back(full);
    }
    return out;
}

StoredPixels readStoredPixels(const std::filesystem::path& file, unsigned long long maxBytes) {
    StoredPixels out;
    visitStoredPixels(file, maxBytes, [&](const StoredPixels& info, const std::uint8_t* bytes, std::size_t size) {
        out = info;
        out.bytes.assign(bytes, bytes + size);
    });
    return out;
}

void visitStoredPixels(const std::filesystem::path& file, unsigned long long maxBytes,
                       const std::function<void(const StoredPixels&, const std::uint8_t*, std::size_t)>& use) {
    registerDecoders();
    const std::string name = "DICOM file '" + file.string() + "'";
    // Read the header first so an absurd Rows×Columns×Frames is refused before PixelData is loaded.
    DcmFileFormat ff;
    OFCondition c = ff.loadFile(file.c_str(), EXS_Unknown, EGL_noChange, kHeaderMaxRead, ERM_autoDetect);
    if (c.bad()) throw InputError(name + ": not readable (" + c.text() + ")");
    DcmDataset* ds = ff.getDataset();
    StoredPixels px;
    FrameHeader h;
    px.rows = static_cast<int>(integer(ds, DCM_Rows, &h).value_or(0));
    px.columns = static_cast<int>(integer(ds, DCM_Columns, &h).value_or(0));
    px.frames = static_cast<int>(integer(ds, DCM_NumberOfFrames, &h).value_or(1));
    px.samplesPerPixel = static_cast<int>(integer(ds, DCM_SamplesPerPixel, &h).value_or(1));
    px.bitsAllocated = static_cast<int>(integer(ds, DCM_BitsAllocated, &h).value_or(0));
    px.bitsStored = static_cast<int>(integer(ds, DCM_BitsStored, &h).value_or(px.bitsAllocated));
    px.highBit = static_cast<int>(integer(ds, DCM_HighBit, &h).value_or(px.bitsStored - 1));
    px.pixelRepresentation = static_cast<int>(integer(ds, DCM_PixelRepresentation, &h).value_or(0));
    px.photometric = str(ds, DCM_PhotometricInterpretation);
    const E_TransferSyntax xfer = ds->getOriginalXfer();
    px.transferSyntax = DcmXfer(xfer).getXferID();
    if (px.rows <= 0 || px.columns <= 0)
        throw InputError(name + ": Rows×Columns " + std::to_string(px.rows) + "×" + std::to_string(px.columns) +
                         " is not a positive image size");
    if (px.frames < 1) px.frames = 1;
    if (px.bitsAllocated != 8 && px.bitsAllocated != 16 && px.bitsAllocated != 32)
        throw InputError(name + ": BitsAllocated " + std::to_string(px.bitsAllocated) + ", expected 8, 16 or 32");
    if (px.bitsStored < 1 || px.bitsStored > px.bitsAllocated || px.highBit < px.bitsStored - 1 || px.highBit >= px.bitsAllocated)
        throw InputError(name + ": BitsStored " + std::to_string(px.bitsStored) + " / HighBit " + std::to_string(px.highBit) +
                         " do not fit BitsAllocated " + std::to_string(px.bitsAllocated));
    const unsigned long long need = static_cast<unsigned long long>(px.rows) * px.columns * px.frames *
                                    static_cast<unsigned long long>(px.samplesPerPixel) * (px.bitsAllocated / 8);
    if (need > maxBytes)
        throw InputError(name + ": Rows×Columns×Frames " + std::to_string(px.rows) + "×" + std::to_string(px.columns) + "×" +
                         std::to_string(px.frames) + " needs " + std::to_string(need) + " bytes, over the limit of " +
                         std::to_string(maxBytes));
    if (!ds->tagExists(DCM_PixelData)) throw InputError(name + ": no PixelData (7FE0,0010)");
    ds->loadAllDataIntoMemory();
    if (xfer == EXS_JPEG2000MulticomponentLosslessOnly || xfer == EXS_JPEG2000Multicomponent)
        throw InputError(name + ": transfer syntax " + transferSyntaxName(px.transferSyntax) + " (multi-component) is not supported");
    if (xfer == EXS_JPEG2000LosslessOnly || xfer == EXS_JPEG2000) {
        if (px.samplesPerPixel != 1)
            throw InputError(name + ": JPEG 2000 with SamplesPerPixel " + std::to_string(px.samplesPerPixel) + " is not supported");
        std::vector<std::uint8_t> decoded(need);
        decodeJpeg2000(ds, px, name, decoded.data());
        use(px, decoded.data(), decoded.size());
        return;
    }
    if (DcmXfer(xfer).isEncapsulated()) {
        c = ds->chooseRepresentation(EXS_LittleEndianExplicit, nullptr);
        if (c.bad() || !ds->canWriteXfer(EXS_LittleEndianExplicit))
            throw InputError(name + ": cannot decode transfer syntax " + transferSyntaxName(px.transferSyntax) + " (" +
                             c.text() + ")");
    }
    DcmElement* pixel = nullptr;
    if (ds->findAndGetElement(DCM_PixelData, pixel).bad() || !pixel) throw InputError(name + ": no PixelData (7FE0,0010)");
    const Uint8* bytes = nullptr;
    Uint16* words = nullptr;
    if (pixel->getUint16Array(words).good() && words) {
        bytes = reinterpret_cast<const Uint8*>(words);
    } else {
        Uint8* b = nullptr;
        if (pixel->getUint8Array(b).bad() || !b) throw InputError(name + ": PixelData has no readable value");
        bytes = b;
    }
    const unsigned long long have = pixel->getLength();
    if (have < need)
        throw InputError(name + ": PixelData has " + std::to_string(have) + " bytes, Rows×Columns×Frames×BitsAllocated " +
                         std::to_string(px.rows) + "×" + std::to_string(px.columns) + "×" + std::to_string(px.frames) + "×" +
                         std::to_string(px.bitsAllocated) + " needs " + std::to_string(need) + " (truncated file?)");
    // DCMTK holds OW data in host byte order; this host is little-endian (checked at build time in
    // the loader), so the bytes are already the Explicit VR Little Endian stream.
    if (xfer == EXS_BigEndianExplicit && px.bitsAllocated == 32) {
        // DCMTK swaps OW in 16-bit words; a 32-bit sample then has its halves in the wrong order.
        std::vector<std::uint8_t> fixed(bytes, bytes + have);
        for (size_t i = 0; i + 3 < fixed.size(); i += 4) {
            std::swap(fixed[i], fixed[i + 2]);
            std::swap(fixed[i + 1], fixed[i + 3]);
        }
        use(px, fixed.data(), fixed.size());
        return;
    }
    use(px, bytes, static_cast<std::size_t>(have));
}

std::string transferSyntaxName(const std::string& uid) {
    const DcmXfer x(uid.c_str());
    if (x.getXfer() == EXS_Unknown) return uid;
    return uid + " (" + x.getXferName() + ")";
}

bool isJpeg2000(const std::string& uid) {
    const E_TransferSyntax x = DcmXfer(uid.c_str()).getXfer();
    return x == EXS_JPEG2000LosslessOnly || x == EXS_JPEG2000 || x == EXS_JPEG2000MulticomponentLosslessOnly ||
           x == EXS_JPEG2000Multicomponent;
}

}  // namespace hdrvr::dicom
