// Camera: the frontal view's orientation in LPS, orthographic/perspective rays, refused settings.
#include "render/camera.h"
#include "support/render_scenes.h"

#include <gtest/gtest.h>

#include <cmath>
#include <utility>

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

TEST(Camera, ProjectIsTheInverseOfRay) {
    // A point on the ray through (x, y), at any distance along it, projects back to (x, y); its depth
    // is its distance from the eye along forward(). Both projections, turned cameras, non-square images.
    const auto v = test::constantVolume(12, 9, 7, 0);
    for (auto proj : {Camera::Projection::Orthographic, Camera::Projection::Perspective}) {
        for (double az : {0.0, 37.0, -120.0}) {
            Camera c;
            c.projection = proj;
            c.azimuth_deg = az;
            c.elevation_deg = 25;
            c.zoom = 1.7;
            c.width = 40;
            c.height = 30;
            const CameraRig rig(c, *v);
            for (auto [x, y] : {std::pair{0.5, 0.5}, {20.0, 15.0}, {39.5, 3.25}, {-10.0, 45.0}}) {
                const Ray r = rig.ray(x, y);
                for (double t : {1.0, 7.5, 30.0}) {
                    const Vec3 p{r.origin[0] + t * r.dir[0], r.origin[1] + t * r.dir[1], r.origin[2] + t * r.dir[2]};
                    const CameraRig::ImagePoint q = rig.project(p);
                    EXPECT_NEAR(q.x, x, 1e-9) << "az " << az << " t " << t;
                    EXPECT_NEAR(q.y, y, 1e-9) << "az " << az << " t " << t;
                    const Vec3 e = rig.eye(), f = rig.forward();
                    EXPECT_NEAR(q.depth, (p[0] - e[0]) * f[0] + (p[1] - e[1]) * f[1] + (p[2] - e[2]) * f[2], 1e-9);
                }
            }
        }
    }
    // The frontal orthographic view: the volume centre lands on the image centre.
    Camera c;
    c.width = c.height = 64;
    const CameraRig rig(c, *v);
    const CameraRig::ImagePoint q = rig.project(volumeCentre(*v));
    EXPECT_NEAR(q.x, 32, 1e-9);
    EXPECT_NEAR(q.y, 32, 1e-9);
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
