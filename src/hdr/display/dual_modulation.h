#pragma once
// Dual-modulation factorization for HDR displays (Seetzen et al., "High Dynamic Range Display
// Systems", SIGGRAPH 2004 — the paper's backend, §2.2): a low-resolution backlight (LED grid or
// projector raster) seen through its point spread function, times a high-resolution LCD panel.
//
// Display model (what the forward simulation computes, at the eye):
//   L(x) = floor + (peak − floor) · B(x) · t(x) + ambient
//   B(x) = leak + (1 − leak) · Σ_e d_e · PSF_e(x) / Σ_e PSF_e(x)   (backlight field, 0 … 1)
//   t(x) = 1/c + (1 − 1/c) · panelOutput(ddl(x))                  (panel transmittance, c = panel contrast)
// with floor = black − peak · leak / c, so a fully closed display shows exactly its stated black.
// Normalising the field by Σ PSF makes "all elements at full drive" exactly peak everywhere, edges included.
#include "hdr/display/display_profile.h"
#include "core/image.h"

#include <cstdint>
#include <string>
#include <vector>

namespace hdrvr {

// How the backlight drive is chosen.
//   JndOptimal: starts from Seetzen's drive and moves it, by up to 24 Jacobi-preconditioned gradient
//     steps with backtracking on drive values the backlight can show, to minimise Σ e⁴ over the pixels,
//     e = the JND error (DICOM GSDF) the forward model predicts: where the panel cannot compensate, a
//     pixel brighter than its backlight (panel fully open) or darker than the backlight times
//     1/contrast (halo); elsewhere the rms of the panel's rounding, which grows where a bright
//     backlight forces the panel down to its coarse steps. Dimming an LED next to bright bone trades a
//     little of the bone's error for much of its halo's. The panel then gets t = target / backlight
//     as for Seetzen. The result is kept only where its p99 and mean JND error on what the display
//     shows (compareInJnd's) are no higher than Seetzen's; else Seetzen's is (Factorization::kept_seetzen).
//     Where Seetzen's clips at most 0.5 % of the pixels the descent is skipped and Seetzen's kept; from
//     its 6th step, every 3rd, a 1-in-16 pixel estimate of that verdict stops it early (Seetzen's kept)
//     where the gap to Seetzen's would not close at the pace it has been closing.
//   Seetzen: local maxima of the need, raised until the field covers it, then panel = target / backlight.
enum class FactorizationMethod { JndOptimal, Seetzen };
const char* toString(FactorizationMethod m);  // "jnd-optimal", "seetzen"
// Throws InputError naming `text` and the accepted names.
FactorizationMethod parseFactorizationMethod(const std::string& text);

// The backlight as a field on a regular grid (elements × oversampling) that is bilinearly
// interpolated to image pixels. Built once per (profile, image size); one thread at a time.
class BacklightModel {
public:
    BacklightModel(const DisplayProfile& profile, int imageWidth, int imageHeight);

    int cols() const { return cols_; }
    int rows() const { return rows_; }
    int gridWidth() const { return gw_; }
    int gridHeight() const { return gh_; }

    // Field on the grid (values 0 … 1, leak included) for element drives in 0 … 1 (cols × rows).
    void field(const std::vector<float>& drives, std::vector<float>& gridField) const;
    // The adjoint of field(): given ∂loss/∂field per grid cell and the field it was taken at, the
    // gradient ∂loss/∂drive per element (cells where the field saturates at 1 pass nothing back).
    void fieldAdjoint(const std::vector<float>& perCell, const std::vector<float>& gridField,
                      std::vector<float>& perElement) const;
    // The same for two inputs at once (the descent's gradient and curvature): one pass over the grid.
    void fieldAdjoint(const std::vector<float>& perCellA, const std::vector<float>& perCellB,
                      const std::vector<float>& gridField, std::vector<float>& perElementA,
                      std::vector<float>& perElementB) const;
    // Fractional grid coordinates of image pixel column x / row y (what sample() interpolates at).
    float gridCoordX(int x) const { return mapX_[x]; }
    float gridCoordY(int y) const { return mapY_[y]; }
    // Bilinear interpolation of a grid field at image pixel (x, y).
    float sample(const std::vector<float>& g, int x, int y) const {
        const float fx = mapX_[x], fy = mapY_[y];
        const int x0 = static_cast<int>(fx), y0 = static_cast<int>(fy);
        const int x1 = x0 + 1 < gw_ ? x0 + 1 : x0, y1 = y0 + 1 < gh_ ? y0 + 1 : y0;
        const float ax = fx - x0, ay = fy - y0;
        const float* r0 = &g[static_cast<size_t>(y0) * gw_];
        const float* r1 = &g[static_cast<size_t>(y1) * gw_];
        return (1 - ay) * ((1 - ax) * r0[x0] + ax * r0[x1]) + ay * ((1 - ax) * r1[x0] + ax * r1[x1]);
    }
    // Grid cell (gx, gy) nearest to image pixel (x, y), and the element that owns a grid cell.
    int gridX(int x) const;
    int gridY(int y) const;
    int elementOfGridX(int gx) const { return gx / over_; }
    int elementOfGridY(int gy) const { return gy / over_; }
    double leak() const { return leak_; }

private:
    int cols_, rows_, over_, gw_, gh_, iw_, ih_;
    double leak_;
    std::vector<float> kernel_;     // separable 1-D PSF on the grid (radial profiles: see .cpp)
    // The PSF summed over each element's cells, per grid coordinate: grid x (or y) sees elements
    // bandFirst … bandFirst + band − 1 with these weights (the field is separable in elements).
    int bandX_ = 1, bandY_ = 1;
    std::vector<int> firstX_, firstY_;
    std::vector<float> weightX_, weightY_;
    // Where one element per cell (projector rasters), grid x sees elements x + runOffset_ … on
    // [runBegin_, runEnd_): there the x pass runs band-major over contiguous cells (weightXT_,
    // band × grid width), which vectorizes; the sums are the same, in the same order.
    int runBegin_ = 0, runEnd_ = 0, runOffset_ = 0;
    std::vector<float> weightXT_;
    std::vector<float> normField_;  // Σ_e PSF_e on the grid, for normalisation
    std::vector<float> mapX_, mapY_;  // image pixel → fractional grid coordinate
    std::vector<int> gridXOf_, gridYOf_;  // image pixel → nearest grid cell
    mutable std::vector<float> scratch_, scratch2_;  // intermediates (a model serves one thread at a time)
    template <int N>
    void adjoint(const std::vector<float>* const* perCell, const std::vector<float>& gridField,
                 std::vector<float>* const* perElement) const;

public:
    // Work buffers reused from frame to frame (a display loop factorizes many frames of one size;
    // fresh multi-megabyte buffers cost more in page faults than the arithmetic).
    struct Workspace {
        std::vector<float> need, dilated, drive, ratio, quantized, field;
        // jnd-optimal: relative light per pixel, gradient and curvature per cell and per element
        std::vector<float> relative, rms, asked, cellGrad, cellCurv, grad, curv, trial;
        // jnd-optimal: the optimised split, beside the caller's Seetzen split until one is chosen
        std::vector<std::uint16_t> optBacklight, optPanel;
        std::vector<float> optField;
        // the GSDF index tabulated on the float bit pattern over this display's luminance range
        // (built on first use; see ShownJnd in the .cpp)
        std::vector<double> jndAt;
        std::vector<float> jndStep;
        std::uint32_t jndFirstBin = 0;
    };
    Workspace& workspace() const { return work_; }

private:
    mutable Workspace work_;
    void separable(const std::vector<float>& drives, std::vector<float>& g) const;
};

struct Factorization {
    std::vector<std::uint16_t> backlight_drive;  // cols × rows, 0 … 2^drive_bits − 1
    std::vector<std::uint16_t> panel_drive;      // image size, 0 … 2^panel_bits − 1
    std::vector<float> field;                    // the backlight field of the quantized drives, on the grid
    size_t clipped_high = 0;  // pixels where the panel would need t > 1 (backlight too dim)
    size_t clipped_low = 0;   // pixels where the panel would need t < 1/c (halo: backlight too bright)
    FactorizationMethod method = FactorizationMethod::JndOptimal;
    // jnd-optimal only: the optimised backlight showed no lower p99 and mean JND error than Seetzen's
    // on this frame, so Seetzen's is used.
    bool kept_seetzen = false;
};

// Splits `target` (cd/m² at the eye, already clamped to the display's range) into drive values.
// `iterations`: Seetzen's refinement passes (the starting point of jnd-optimal too). Deterministic:
// the same bits for any thread count.
Factorization factorizeDualModulation(const Image& target, const DisplayProfile& profile, const BacklightModel& model,
                                      int iterations = 3, FactorizationMethod method = FactorizationMethod::JndOptimal);
// The same, reusing `out`'s buffers (for display loops and benchmarks).
void factorizeDualModulation(const Image& target, const DisplayProfile& profile, const BacklightModel& model,
                             int iterations, Factorization& out,
                             FactorizationMethod method = FactorizationMethod::JndOptimal);

// The forward model: what the display shows (cd/m² at the eye) for given drive values.
Image simulateDualModulation(const Factorization& f, const DisplayProfile& profile, const BacklightModel& model,
                             int width, int height);

}  // namespace hdrvr
