#pragma once
// Helpers for the DICOM tests: digests (OpenSSL libcrypto), a small NIfTI-1 reader (zlib), and
// dcm2niix's voxel order (rows flipped: NIfTI j runs anterior→posterior reversed).
#include "core/volume.h"

#include <nlohmann/json.hpp>
#include <openssl/evp.h>
#include <zlib.h>

#include <array>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>
#include <unistd.h>
#include <vector>

namespace hdrvr::test {

inline std::string sharedData() { return HDRVR_SHARED_DATA; }

// A folder under the system's temporary folder, unique to this process and object, removed with
// everything in it at the end of its scope. Created unless `create` is false (for a writer that must
// make its output folder itself).
struct TempDir {
    std::filesystem::path path;
    explicit TempDir(const std::string& prefix = "hdrvr-dicom-test", bool create = true) {
        static int n = 0;
        path = std::filesystem::temp_directory_path() / (prefix + "-" + std::to_string(::getpid()) + "-" + std::to_string(n++));
        if (create) std::filesystem::create_directories(path);
    }
    ~TempDir() {
        std::error_code ec;
        std::filesystem::remove_all(path, ec);
    }
    TempDir(const TempDir&) = delete;
    TempDir& operator=(const TempDir&) = delete;
};

inline std::string hexDigest(const EVP_MD* md, const void* data, size_t n) {
    unsigned char out[EVP_MAX_MD_SIZE];
    unsigned int len = 0;
    EVP_Digest(data, n, out, &len, md, nullptr);
    static const char* hex = "0123456789abcdef";
    std::string s;
    for (unsigned i = 0; i < len; ++i) s += hex[out[i] >> 4], s += hex[out[i] & 15];
    return s;
}
inline std::string sha256(const std::vector<int16_t>& v) { return hexDigest(EVP_sha256(), v.data(), v.size() * 2); }
inline std::string md5(const std::vector<uint8_t>& v) { return hexDigest(EVP_md5(), v.data(), v.size()); }

inline nlohmann::json readJson(const std::string& path) {
    std::ifstream in(path);
    return nlohmann::json::parse(in);
}

// dcm2niix's stored int16 voxels for a volume in HU: (HU − inter) / slope, rows flipped.
inline std::vector<int16_t> niftiOrderStored(const Volume& v, double slope, double inter) {
    std::vector<int16_t> out(v.voxelCount());
    const int nx = v.dims[0], ny = v.dims[1], nz = v.dims[2];
    for (int k = 0; k < nz; ++k)
        for (int j = 0; j < ny; ++j)
            for (int i = 0; i < nx; ++i)
                out[(static_cast<size_t>(k) * ny + (ny - 1 - j)) * nx + i] =
                    static_cast<int16_t>(std::lround((v.at(i, j, k) - inter) / slope));
    return out;
}

// A NIfTI-1 file (.nii or .nii.gz) as scaled values with its qform as a 4×4 (RAS, mm).
struct Nifti {
    std::array<int, 3> dims{};
    std::array<double, 3> pixdim{};
    std::array<std::array<double, 4>, 3> qform{};  // voxel (i,j,k,1) → RAS mm
    std::vector<float> values;
};

inline Nifti readNifti(const std::string& path) {
    gzFile f = gzopen(path.c_str(), "rb");
    if (!f) throw std::runtime_error("cannot open " + path);
    std::vector<unsigned char> buf;
    unsigned char chunk[1 << 16];
    int got;
    while ((got = gzread(f, chunk, sizeof chunk)) > 0) buf.insert(buf.end(), chunk, chunk + got);
    gzclose(f);
    if (buf.size() < 352) throw std::runtime_error("short NIfTI " + path);
    const auto rd = [&](size_t off, auto v) {
        std::memcpy(&v, buf.data() + off, sizeof v);
        return v;
    };
    Nifti n;
    for (int a = 0; a < 3; ++a) n.dims[a] = rd(40 + 2 * (a + 1), int16_t{});
    for (int a = 0; a < 3; ++a) n.pixdim[a] = rd(76 + 4 * (a + 1), float{});
    const double qfac = rd(76, float{}) < 0 ? -1 : 1;
    const int16_t datatype = rd(70, int16_t{});
    const float voxOffset = rd(108, float{});
    float slope = rd(112, float{}), inter = rd(116, float{});
    if (slope == 0) slope = 1;
    // Quaternion → rotation (NIfTI-1 header comments, "METHOD 2").
    const double b = rd(256, float{}), c = rd(260, float{}), d = rd(264, float{});
    const double a = std::sqrt(std::max(0.0, 1.0 - (b * b + c * c + d * d)));
    const double R[3][3] = {{a * a + b * b - c * c - d * d, 2 * (b * c - a * d), 2 * (b * d + a * c)},
                            {2 * (b * c + a * d), a * a + c * c - b * b - d * d, 2 * (c * d - a * b)},
                            {2 * (b * d - a * c), 2 * (c * d + a * b), a * a + d * d - c * c - b * b}};
    const double off[3] = {rd(268, float{}), rd(272, float{}), rd(276, float{})};
    for (int r = 0; r < 3; ++r) {
        n.qform[r] = {R[r][0] * n.pixdim[0], R[r][1] * n.pixdim[1], R[r][2] * n.pixdim[2] * qfac, off[r]};
    }
    const size_t count = static_cast<size_t>(n.dims[0]) * n.dims[1] * n.dims[2];
    n.values.resize(count);
    const unsigned char* p = buf.data() + static_cast<size_t>(voxOffset);
    if (datatype != 4) throw std::runtime_error("NIfTI datatype " + std::to_string(datatype) + " not int16 in " + path);
    for (size_t i = 0; i < count; ++i) {
        int16_t v;
        std::memcpy(&v, p + 2 * i, 2);
        n.values[i] = static_cast<float>(v) * slope + inter;
    }
    return n;
}

}  // namespace hdrvr::test
