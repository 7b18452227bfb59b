// Camera: the frontal view's orientation in LPS, orthographic/perspective rays, refused settings.
#include "render/camera.h"
#include "support/render_scenes.h"

#include <gtest/gtest.h>

#include <cmath>

namespace hdrvr {
namespace {

TEST(Camera, FrontalViewLooksPosteriorWithLeftOnTheRight) {
    const auto v = test::constantVolume(10, 10, 10, 0);
    Camera c;
    c.width = c.height = 10;
    const CameraRig rig(c, *v);
    EXPECT_NEAR(rig.forward()[1], 1.0, 1e-12);  // +P
    const Ray left = rig.ray(0.5, 5), right = rig.ray(9.5, 5), top = rig.ray(5, 0.5);
    EXPECT_GT(right.origin[0], left.origin[0]);  // +L on the image's right
    EXPECT_GT(top.origin[2], rig.ray(5, 9.5).origin[2]);  // superior up
}

TEST(Camera, AzimuthAndElevationTurnTheView) {
    const auto v = test::constantVolume(10, 10, 10, 0);
    Camera c;
    c.azimuth_deg = 90;
    const CameraRig side(c, *v);
    EXPECT_NEAR(side.forward()[0], -1.0, 1e-12);  // from the patient's left, looking right
    c.azimuth_deg = 0;
    c.elevation_deg = 90;
    const CameraRig top(c, *v);
    EXPECT_NEAR(top.forward()[2], -1.0, 1e-12);  // from superior, looking down
}

TEST(Camera, PerspectiveRaysStartAtTheEyeAndDiverge) {
    const auto v = test::constantVolume(10, 10, 10, 0);
    Camera c;
    c.projection = Camera::Projection::Perspective;
    c.width = 8;
    c.height = 6;
    const CameraRig rig(c, *v);
    const Ray a = rig.ray(0.5, 3), b = rig.ray(7.5, 3);
    for (int d = 0; d < 3; ++d) EXPECT_DOUBLE_EQ(a.origin[d], b.origin[d]);
    EXPECT_LT(a.dir[0], 0);
    EXPECT_GT(b.dir[0], 0);
    EXPECT_NEAR(a.dir[0] * a.dir[0] + a.dir[1] * a.dir[1] + a.dir[2] * a.dir[2], 1.0, 1e-12);
}

TEST(Camera, BadSettingsAreRefused) {
    const auto v = test::constantVolume(2, 2, 2, 0);
    Camera c;
    c.zoom = 0;
    EXPECT_THROW((CameraRig{c, *v}), InputError);
    c.zoom = 1;
    c.width = 0;
    EXPECT_THROW((CameraRig{c, *v}), InputError);
    c.width = 4;
    c.fov_deg = 180;
    EXPECT_THROW((CameraRig{c, *v}), InputError);
}

}  // namespace
}  // namespace hdrvr
