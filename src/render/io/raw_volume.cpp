#include "render/io/raw_volume.h"

#include "core/error.h"

#include <zlib.h>

#include <cstdint>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>
#include <vector>

namespace hdrvr {

namespace {

size_t bytesPer(RawSampleType t) {
    switch (t) {
        case RawSampleType::U8: return 1;
        case RawSampleType::F32LE: return 4;
        default: return 2;
    }
}

std::vector<std::uint8_t> readAll(const std::filesystem::path& file) {
    const std::string name = file.string();
    if (name.size() > 3 && name.compare(name.size() - 3, 3, ".gz") == 0) {
        gzFile gz = gzopen(name.c_str(), "rb");
        if (!gz) throw InputError("raw volume '" + name + "': cannot open");
        std::vector<std::uint8_t> out;
        std::vector<std::uint8_t> buf(1 << 16);
        for (;;) {
            const int n = gzread(gz, buf.data(), static_cast<unsigned>(buf.size()));
            if (n < 0) {
                gzclose(gz);
                throw InputError("raw volume '" + name + "': gzip data is corrupt");
            }
            if (n == 0) break;
            out.insert(out.end(), buf.begin(), buf.begin() + n);
        }
        gzclose(gz);
        return out;
    }
    std::ifstream in(file, std::ios::binary);
    if (!in) throw InputError("raw volume '" + name + "': cannot open");
    return std::vector<std::uint8_t>(std::istreambuf_iterator<char>(in), {});
}

std::array<double, 3> parseTriple(const std::string& s, const std::string& what) {
    std::array<double, 3> v{};
    std::istringstream in(s);
    char x1 = 0, x2 = 0;
    if (!(in >> v[0] >> x1 >> v[1] >> x2 >> v[2]) || x1 != 'x' || x2 != 'x' || !in.eof())
        throw InputError("raw volume spec: " + what + " '" + s + "'; expected AxBxC");
    return v;
}

}  // namespace

RawVolumeSpec parseRawVolumeSpec(const std::string& text) {
    std::vector<std::string> parts;
    std::string cur;
    for (char c : text) {
        if (c == ':') {
            parts.push_back(cur);
            cur.clear();
        } else {
            cur += c;
        }
    }
    parts.push_back(cur);
    if (parts.size() < 3)
        throw InputError("raw volume spec '" + text + "'; expected FILE:WxHxD:TYPE[:SXxSYxSZ]");
    // The file may contain ':'; the last two or three parts are the dims, type and spacing.
    const bool hasSpacing = parts.size() >= 4 && parts.back().find('x') != std::string::npos &&
                            parts[parts.size() - 2].find('x') == std::string::npos;
    const size_t nTail = hasSpacing ? 3 : 2;
    RawVolumeSpec s;
    std::string file;
    for (size_t i = 0; i + nTail < parts.size(); ++i) file += (i ? ":" : "") + parts[i];
    s.file = file;
    const auto dims = parseTriple(parts[parts.size() - nTail], "dims");
    for (int d = 0; d < 3; ++d) {
        if (dims[d] < 1 || dims[d] > 65536 || dims[d] != std::floor(dims[d]))
            throw InputError("raw volume spec: dimension " + std::to_string(dims[d]) + "; expected an integer 1 … 65536");
        s.dims[d] = static_cast<int>(dims[d]);
    }
    const std::string type = parts[parts.size() - nTail + 1];
    if (type == "uint8") s.type = RawSampleType::U8;
    else if (type == "uint16le") s.type = RawSampleType::U16LE;
    else if (type == "uint16be") s.type = RawSampleType::U16BE;
    else if (type == "int16le") s.type = RawSampleType::I16LE;
    else if (type == "int16be") s.type = RawSampleType::I16BE;
    else if (type == "float32le") s.type = RawSampleType::F32LE;
    else
        throw InputError("raw volume spec: sample type '" + type +
                         "'; expected one of uint8, uint16le, uint16be, int16le, int16be, float32le");
    if (hasSpacing) {
        s.spacing_mm = parseTriple(parts.back(), "spacing");
        for (double v : s.spacing_mm)
            if (!(v > 0)) throw InputError("raw volume spec: spacing " + std::to_string(v) + " mm; expected > 0 mm");
    }
    return s;
}

Volume readRawVolume(const RawVolumeSpec& spec) {
    const auto bytes = readAll(spec.file);
    Volume v;
    v.dims = spec.dims;
    v.spacing_mm = spec.spacing_mm;
    const size_t n = v.voxelCount();
    const size_t need = n * bytesPer(spec.type);
    if (bytes.size() != need)
        throw InputError("raw volume '" + spec.file.string() + "': " + std::to_string(bytes.size()) + " bytes; expected " +
                         std::to_string(need) + " for " + std::to_string(v.dims[0]) + "x" + std::to_string(v.dims[1]) + "x" +
                         std::to_string(v.dims[2]) + " samples");
    v.hu.resize(n);
    const std::uint8_t* b = bytes.data();
    for (size_t i = 0; i < n; ++i) {
        switch (spec.type) {
            case RawSampleType::U8: v.hu[i] = b[i]; break;
            case RawSampleType::U16LE: v.hu[i] = static_cast<float>(b[2 * i] | (b[2 * i + 1] << 8)); break;
            case RawSampleType::U16BE: v.hu[i] = static_cast<float>((b[2 * i] << 8) | b[2 * i + 1]); break;
            case RawSampleType::I16LE:
                v.hu[i] = static_cast<float>(static_cast<std::int16_t>(b[2 * i] | (b[2 * i + 1] << 8)));
                break;
            case RawSampleType::I16BE:
                v.hu[i] = static_cast<float>(static_cast<std::int16_t>((b[2 * i] << 8) | b[2 * i + 1]));
                break;
            case RawSampleType::F32LE: {
                std::uint32_t u = std::uint32_t(b[4 * i]) | std::uint32_t(b[4 * i + 1]) << 8 |
                                  std::uint32_t(b[4 * i + 2]) << 16 | std::uint32_t(b[4 * i + 3]) << 24;
                float f;
                std::memcpy(&f, &u, 4);
                v.hu[i] = f;
                break;
            }
        }
    }
    v.description = "raw volume " + spec.file.filename().string();
    return v;
}

bool isStanfordCtHeadFolder(const std::filesystem::path& folder) {
    std::error_code ec;
    return std::filesystem::is_directory(folder, ec) && std::filesystem::exists(folder / "CThead.1", ec);
}

Volume readStanfordCtHead(const std::filesystem::path& folder, const ProgressCallback& progress) {
    if (!isStanfordCtHeadFolder(folder))
        throw InputError("Stanford CT head folder '" + folder.string() + "': no CThead.1 in it");
    int n = 0;
    while (std::filesystem::exists(folder / ("CThead." + std::to_string(n + 1)))) ++n;
    Volume v;
    v.dims = {256, 256, n};
    v.spacing_mm = {1, 1, 2};
    // Rows run anterior → posterior and columns right → left as in DICOM axial images, but slice 1 is
    // the top of the head: the stacking direction is inferior (−z in LPS).
    v.axis = {{{1, 0, 0}, {0, 1, 0}, {0, 0, -1}}};
    v.hu.resize(v.voxelCount());
    const size_t slice = 256 * 256;
    for (int k = 0; k < n; ++k) {
        if (progress && !progress("read", k, n, "slices")) throw Cancelled();
        const auto file = folder / ("CThead." + std::to_string(k + 1));
        const auto bytes = readAll(file);
        if (bytes.size() != 2 * slice)
            throw InputError("Stanford CT head slice '" + file.string() + "': " + std::to_string(bytes.size()) +
                             " bytes; expected 131072 (256x256 uint16)");
        for (size_t i = 0; i < slice; ++i)
            v.hu[k * slice + i] = static_cast<float>((bytes[2 * i] << 8) | bytes[2 * i + 1]);
    }
    v.modality = "CT";
    v.description = "Stanford CT head (raw, 1:1:2)";
    return v;
}

}  // namespace hdrvr
