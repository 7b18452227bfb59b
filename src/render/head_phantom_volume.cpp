#include "render/head_phantom_volume.h"

#include "core/error.h"
#include "core/head_phantom_model.h"

#include <string>

namespace hdrvr {

Volume headPhantomVolume(const std::array<int, 3>& dims, const std::array<double, 3>& spacing_mm) {
    for (int a = 0; a < 3; ++a)
        if (dims[a] < 1 || !(spacing_mm[a] > 0))
            throw InputError("head phantom volume: " + std::to_string(dims[0]) + "×" + std::to_string(dims[1]) + "×" +
                             std::to_string(dims[2]) + " voxels and their spacing must be positive");
    Volume v;
    v.dims = dims;
    v.spacing_mm = spacing_mm;
    // Centred as the DICOM writer centres its grid: voxel centres at ±(n − 1)·spacing / 2.
    for (int a = 0; a < 3; ++a) v.origin_mm[a] = -(dims[a] - 1) * spacing_mm[a] / 2;
    v.modality = "CT";
    v.values_hu = true;
    v.description = "head phantom";
    v.hu.resize(v.voxelCount());
    for (int k = 0; k < dims[2]; ++k)
        for (int j = 0; j < dims[1]; ++j)
            for (int i = 0; i < dims[0]; ++i)
                v.hu[v.index(i, j, k)] = headPhantomVoxelHu(v.origin_mm[0] + i * spacing_mm[0], v.origin_mm[1] + j * spacing_mm[1],
                                                            v.origin_mm[2] + k * spacing_mm[2], spacing_mm);
    return v;
}

}  // namespace hdrvr
