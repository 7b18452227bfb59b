#pragma once
// The tone-mapped preview at `stops` f-stops on lcd-desktop-300: the 8-bit grey image a standard
// display shows of an absolute-luminance image (cd/m²). The render and present previews
// (preview_+Nstops.png) and the render's DICOM Secondary Capture are this image.
#include "core/image.h"
#include "hdr/display/tone_map.h"

namespace hdrvr::cli {

DriveImage exposurePreview(const Image& luminance, double stops);

}  // namespace hdrvr::cli
