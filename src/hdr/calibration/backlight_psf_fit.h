#pragma once
// Dual-modulation displays: the backlight's point spread function (PSF) from a photograph of a single
// lit LED (or projector element) through a fully open panel, in cd/m² (an EXR from a calibrated
// camera or imaging photometer). The result fills a profile's backlight.psf: a Gaussian sigma in
// element spacings and a measured radial profile (backlight.psf.radial / radial_step).
#include "core/image.h"

#include <vector>

namespace hdrvr {

struct BacklightPsfFit {
    double centreX = 0, centreY = 0;  // pixels (centroid of the light above background)
    double background_cd_m2 = 0;      // median of the capture's border (stray light, panel leak)
    double peak_cd_m2 = 0;            // fitted Gaussian amplitude above background
    double sigma = 0;                 // Gaussian standard deviation, in element spacings
    std::vector<double> radial;       // mean light above background at r = i·radialStep spacings, 1 at r = 0
    double radialStep = 0.25;         // element spacings
    double rmsResidual = 0;           // of the Gaussian fit, relative to peak_cd_m2
};

// `spacingPx`: the distance between neighbouring LEDs in capture pixels. The profile is sampled out to
// `maxRadius` spacings (clipped to the capture). Throws InputError when the capture is empty, has no
// light above its border, holds NaN/Inf or negative values, or spacingPx/radialStep/maxRadius are not
// positive.
BacklightPsfFit fitBacklightPsf(const Image& capture, double spacingPx, double radialStep = 0.25, double maxRadius = 4.0);

}  // namespace hdrvr
