#include "dicom/jpeg2000_decoder.h"

#include <openjpeg.h>

#include <algorithm>
#include <cstring>
#include <memory>

namespace hdrvr::dicom {

namespace {

struct MemoryStream {
    const std::uint8_t* data;
    OPJ_SIZE_T size, pos;
};

OPJ_SIZE_T readFn(void* buffer, OPJ_SIZE_T n, void* user) {
    auto* m = static_cast<MemoryStream*>(user);
    if (m->pos >= m->size) return static_cast<OPJ_SIZE_T>(-1);
    const OPJ_SIZE_T k = std::min(n, m->size - m->pos);
    std::memcpy(buffer, m->data + m->pos, k);
    m->pos += k;
    return k;
}
OPJ_OFF_T skipFn(OPJ_OFF_T n, void* user) {
    auto* m = static_cast<MemoryStream*>(user);
    if (n < 0) {
        const OPJ_SIZE_T back = std::min<OPJ_SIZE_T>(m->pos, static_cast<OPJ_SIZE_T>(-n));
        m->pos -= back;
        return -static_cast<OPJ_OFF_T>(back);
    }
    const OPJ_SIZE_T k = std::min<OPJ_SIZE_T>(static_cast<OPJ_SIZE_T>(n), m->size - m->pos);
    m->pos += k;
    return static_cast<OPJ_OFF_T>(k);
}
OPJ_BOOL seekFn(OPJ_OFF_T n, void* user) {
    auto* m = static_cast<MemoryStream*>(user);
    if (n < 0 || static_cast<OPJ_SIZE_T>(n) > m->size) return OPJ_FALSE;
    m->pos = static_cast<OPJ_SIZE_T>(n);
    return OPJ_TRUE;
}
void quiet(const char*, void*) {}

}  // namespace

std::string decodeJpeg2000Frame(const std::uint8_t* data, std::size_t size, int rows, int columns, int bitsAllocated,
                                std::uint8_t* out) {
    if (size < 12) return "JPEG 2000 codestream of " + std::to_string(size) + " bytes is too short";
    // A JP2 file starts with the signature box; a raw codestream with SOC FF4F.
    static const std::uint8_t jp2[] = {0x00, 0x00, 0x00, 0x0C, 0x6A, 0x50, 0x20, 0x20};
    const OPJ_CODEC_FORMAT format = std::memcmp(data, jp2, sizeof jp2) == 0 ? OPJ_CODEC_JP2 : OPJ_CODEC_J2K;
    std::unique_ptr<opj_codec_t, decltype(&opj_destroy_codec)> codec(opj_create_decompress(format), opj_destroy_codec);
    if (!codec) return "OpenJPEG could not create a decoder";
    opj_set_error_handler(codec.get(), quiet, nullptr);
    opj_set_warning_handler(codec.get(), quiet, nullptr);
    opj_set_info_handler(codec.get(), quiet, nullptr);
    opj_dparameters_t params;
    opj_set_default_decoder_parameters(&params);
    if (!opj_setup_decoder(codec.get(), &params)) return "OpenJPEG decoder setup failed";
    MemoryStream mem{data, size, 0};
    std::unique_ptr<opj_stream_t, decltype(&opj_stream_destroy)> stream(opj_stream_create(1 << 16, OPJ_TRUE), opj_stream_destroy);
    opj_stream_set_user_data(stream.get(), &mem, nullptr);
    opj_stream_set_user_data_length(stream.get(), size);
    opj_stream_set_read_function(stream.get(), readFn);
    opj_stream_set_skip_function(stream.get(), skipFn);
    opj_stream_set_seek_function(stream.get(), seekFn);
    opj_image_t* raw = nullptr;
    if (!opj_read_header(stream.get(), codec.get(), &raw) || !raw) return "JPEG 2000 header not readable";
    std::unique_ptr<opj_image_t, decltype(&opj_image_destroy)> image(raw, opj_image_destroy);
    if (!opj_decode(codec.get(), stream.get(), image.get()) || !opj_end_decompress(codec.get(), stream.get()))
        return "JPEG 2000 codestream did not decode";
    if (image->numcomps != 1) return "JPEG 2000 image has " + std::to_string(image->numcomps) + " components, expected 1";
    const opj_image_comp_t& c = image->comps[0];
    if (static_cast<int>(c.w) != columns || static_cast<int>(c.h) != rows || !c.data)
        return "JPEG 2000 image is " + std::to_string(c.w) + "×" + std::to_string(c.h) + ", header says " + std::to_string(columns) +
               "×" + std::to_string(rows);
    const size_t n = static_cast<size_t>(rows) * columns;
    const size_t bpp = static_cast<size_t>(bitsAllocated / 8);
    for (size_t i = 0; i < n; ++i) {
        const auto v = static_cast<std::uint32_t>(c.data[i]);  // two's complement bits for signed data
        for (size_t b = 0; b < bpp; ++b) out[i * bpp + b] = static_cast<std::uint8_t>(v >> (8 * b));
    }
    return "";
}

}  // namespace hdrvr::dicom
