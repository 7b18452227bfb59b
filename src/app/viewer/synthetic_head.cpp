#include "app/viewer/synthetic_head.h"

#include "render/head_phantom_volume.h"

#include <algorithm>

namespace hdrvr::viewer {

Volume syntheticHead(int n) {
    const int nz = std::max(2, 3 * n / 4);
    return headPhantomVolume({n, n, nz}, {200.0 / n, 200.0 / n, 160.0 / nz});
}

}  // namespace hdrvr::viewer
