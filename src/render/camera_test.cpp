#include "render/camera.h"

#include <gtest/gtest.h>

#include <cmath>

namespace rowtrace {
namespace {

// Tachyon's frame for a camera at the origin looking down +z with +y up: right is +x.
Camera TachyonCamera(Projection projection) {
  Camera c;
  c.projection = projection;
  c.eye = {0, 0, 0};
  c.look_at = {0, 0, 1};
  c.up = {0, 1, 0};
  return c;
}

// Tachyon's pixel (column x from the left, row y from the bottom, both from 0) as a film
// position: it samples its pixels half a pixel right of and above their centres.
float FilmX(int x) { return static_cast<float>(x) + 0.5f; }
float FilmY(int y, int height) { return static_cast<float>(height - 1 - y) + 0.5f; }

TEST(TachyonCamera, PerspectiveWindowIsOneOverZoomHigh) {
  for (float zoom : {1.0f, 2.5f}) {
    Camera c = TachyonCamera(Projection::kPerspective);
    c.zoom = zoom;
    const int w = 200, h = 100;
    const CameraModel cam(c, w, h);
    // Column x samples left + (x + 1) px / W of a window W / H / zoom wide at distance 1.
    const float px = 2.0f / zoom, py = 1.0f / zoom;
    for (int x : {0, 37, 99, 199}) {
      for (int y : {0, 49, 99}) {
        const Ray r = cam.GenerateRay(FilmX(x), FilmY(y, h));
        EXPECT_EQ(r.org, c.eye);
        EXPECT_NEAR(r.dir.z, 1.0f, 1e-6f);
        EXPECT_NEAR(r.dir.x, -px / 2 + (x + 1) * px / w, 1e-5f) << x << "," << y;
        EXPECT_NEAR(r.dir.y, -py / 2 + (y + 1) * py / h, 1e-5f) << x << "," << y;
      }
    }
  }
}

TEST(TachyonCamera, AspectRatioAndFrustumSetTheWindow) {
  Camera c = TachyonCamera(Projection::kPerspective);
  c.aspect = 2;  // the window is half as wide for the same image
  const CameraModel wide(c, 100, 100);
  EXPECT_NEAR(wide.GenerateRay(FilmX(99), FilmY(99, 100)).dir.x, 0.25f, 1e-5f);
  EXPECT_NEAR(wide.GenerateRay(FilmX(99), FilmY(99, 100)).dir.y, 0.5f, 1e-5f);
  c.aspect = 1;
  c.frustum = true;
  c.window = {-0.1f, 0.3f, -0.2f, 0.6f};
  const CameraModel frustum(c, 40, 80);
  EXPECT_NEAR(frustum.GenerateRay(FilmX(39), FilmY(79, 80)).dir.x, 0.3f, 1e-5f);
  EXPECT_NEAR(frustum.GenerateRay(FilmX(39), FilmY(79, 80)).dir.y, 0.6f, 1e-5f);
  EXPECT_NEAR(frustum.GenerateRay(FilmX(-1), FilmY(-1, 80)).dir.x, -0.1f, 1e-5f);
}

TEST(TachyonCamera, OrthographicRaysAreParallelAndSpreadOverTheWindow) {
  Camera c = TachyonCamera(Projection::kOrthographic);
  c.zoom = 0.25f;  // a window 4 units high
  c.eye = {1, 2, 3};
  c.look_at = {1, 2, 4};
  const CameraModel cam(c, 64, 64);
  EXPECT_FALSE(cam.CentralProjection());
  for (int x : {0, 31, 63}) {
    const Ray r = cam.GenerateRay(FilmX(x), FilmY(10, 64));
    EXPECT_NEAR(Length(r.dir - Vec3f(0, 0, 1)), 0.0f, 1e-6f);
    EXPECT_NEAR(r.org.x, 1 + (-2 + (x + 1) * 4.0f / 64), 1e-5f);
    EXPECT_NEAR(r.org.y, 2 + (-2 + 11 * 4.0f / 64), 1e-5f);
    EXPECT_NEAR(r.org.z, 3, 1e-6f);
  }
  float fx, fy;
  EXPECT_FALSE(cam.Project(Vec3f(1, 2, 10), &fx, &fy));
}

TEST(TachyonCamera, FisheyeTurnsByTheWindowsAngle) {
  Camera c = TachyonCamera(Projection::kFisheye);
  c.zoom = 0.5f;  // 4 radians across a square image
  const int n = 80;
  const CameraModel cam(c, n, n);
  for (int x : {0, 20, 39, 70}) {
    const float ax = -1 + (x + 1) * 2.0f / n;  // radians to the right of the view
    const float ay = -1 + (40 + 1) * 2.0f / n;
    const Vec3f d = cam.GenerateRay(FilmX(x), FilmY(40, n)).dir;
    EXPECT_NEAR(Length(d), 1.0f, 1e-5f);
    EXPECT_NEAR(d.y, std::sin(ay), 1e-5f) << x;
    EXPECT_NEAR(d.x, std::cos(ay) * std::sin(ax), 1e-5f) << x;
    EXPECT_NEAR(d.z, std::cos(ay) * std::cos(ax), 1e-5f) << x;
  }
}

TEST(TachyonCamera, LensRaysMeetAtTheFocalDistance) {
  Camera c = TachyonCamera(Projection::kPerspective);
  c.aperture = 0.2f;
  c.focal_distance = 7;
  const CameraModel cam(c, 50, 50);
  EXPECT_FALSE(cam.CentralProjection());
  const Ray centre = cam.GenerateRay(12.5f, 30.25f);
  EXPECT_EQ(centre.org, c.eye);
  // The focus moves along the pinhole's ray; the field of view does not change.
  const Vec3f focus = centre.org + centre.dir;
  EXPECT_NEAR(focus.z, 7.0f, 1e-5f);
  EXPECT_NEAR(focus.x, 7 * (-0.5f + 13 / 50.0f), 1e-5f);
  EXPECT_NEAR(focus.y, 7 * (-0.5f + (50 - 30.25f + 0.5f) / 50.0f), 1e-5f);
  for (auto [u, v] : {std::pair{0.0f, 0.0f}, std::pair{0.9f, 0.3f}, std::pair{0.5f, 0.99f}}) {
    const Ray r = cam.GenerateRay(12.5f, 30.25f, u, v);
    EXPECT_NEAR(Length(r.org + r.dir - focus), 0.0f, 1e-4f);
    // The lens is a square of side `aperture` times the window, in the image's plane.
    EXPECT_NEAR(r.org.z, 0.0f, 1e-6f);
    EXPECT_NEAR(r.org.x, (u - 0.5f) * 0.2f, 1e-6f);
    EXPECT_NEAR(r.org.y, (v - 0.5f) * 0.2f, 1e-6f);
  }
}

TEST(TachyonCamera, ProjectInvertsThePerspectiveRay) {
  Camera c = TachyonCamera(Projection::kPerspective);
  c.eye = {0.3f, -1, 2};
  c.look_at = {1, 1, 5};
  c.up = {0, 0, 1};
  c.zoom = 1.7f;
  c.aspect = 1.2f;
  const CameraModel cam(c, 300, 200);
  ASSERT_TRUE(cam.CentralProjection());
  for (auto [fx, fy] :
       {std::pair{10.0f, 20.0f}, std::pair{150.0f, 100.0f}, std::pair{299.0f, 3.5f}}) {
    const Ray r = cam.GenerateRay(fx, fy);
    float gx, gy;
    ASSERT_TRUE(cam.Project(r.org + r.dir * 9.0f, &gx, &gy));
    EXPECT_NEAR(gx, fx, 1e-3f);
    EXPECT_NEAR(gy, fy, 1e-3f);
  }
}

}  // namespace
}  // namespace rowtrace
