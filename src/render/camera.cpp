#include "bihrt/render/camera.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "pixel_batches.hpp"

namespace bihrt {

namespace {

float radians(float degrees) {
  return degrees * std::numbers::pi_v<float> / 180.0f;
}

}  // namespace

CameraSpec frame_bounds(const BBox& bounds, float aspect, float view_distance, float fov_degrees) {
  CameraSpec spec;
  spec.fov_degrees = fov_degrees;
  spec.look_at = bounds.is_empty() ? Vec3{0.0f} : bounds.center();
  const float diagonal = bounds.diagonal();
  const float radius = diagonal > 0.0f ? 0.5f * diagonal : 1.0f;
  // The sphere fits when its radius subtends half the narrower field of view.
  const float half_vertical = 0.5f * radians(fov_degrees);
  const float half_horizontal = std::atan(std::tan(half_vertical) * aspect);
  const float half = std::min(half_vertical, half_horizontal);
  const float distance = radius / std::sin(half) * view_distance;
  // Front-right and a little above: the built-ins face +z with y up.
  const Vec3 direction = normalize(Vec3{0.5f, 0.35f, 1.0f});
  spec.eye = spec.look_at + direction * distance;
  return spec;
}

void PinholeCamera::primary_rays_4x4(int x0, int y0, float time, Ray* out) const {
  // The directions in one loop over the 16 pixels, as wide as the CPU allows; the rays are
  // written in a second loop.
  float direction[3][detail::kBlockPixels];
  detail::block_directions(*this, x0, y0, direction);
  for (int i = 0; i < detail::kBlockPixels; ++i) {
    Ray& ray = out[i];
    ray.origin = spec_.eye;
    ray.direction = {direction[0][i], direction[1][i], direction[2][i]};
    ray.tmin = 0.0f;
    ray.tmax = kInfinity;
    ray.time = time;
  }
}

Result<PinholeCamera> PinholeCamera::create(const CameraSpec& spec, int width, int height) {
  if (width <= 0 || height <= 0)
    return Error{"image size " + std::to_string(width) + "x" + std::to_string(height) +
                 " is not positive"};
  if (!(spec.fov_degrees > 0.0f && spec.fov_degrees < 180.0f))
    return Error{"field of view " + std::to_string(spec.fov_degrees) +
                 " is not in (0, 180) degrees"};
  if (!is_finite(spec.eye) || !is_finite(spec.look_at) || !is_finite(spec.up))
    return Error{"camera position, look-at point and up vector must be finite"};
  const Vec3 forward = normalize(spec.look_at - spec.eye);
  if (!(length(spec.look_at - spec.eye) > 0.0f)) return Error{"camera eye equals look-at point"};
  const Vec3 right = cross(forward, spec.up);
  if (!(length(right) > 1e-6f * length(spec.up)))
    return Error{"camera up vector is zero or parallel to the view direction"};

  PinholeCamera camera;
  camera.spec_ = spec;
  camera.width_ = width;
  camera.height_ = height;
  camera.inv_width_ = 1.0f / static_cast<float>(width);
  camera.inv_height_ = 1.0f / static_cast<float>(height);
  const float half_height = std::tan(0.5f * radians(spec.fov_degrees));
  const float aspect = static_cast<float>(width) / static_cast<float>(height);
  camera.forward_ = forward;
  camera.right_ = normalize(right) * (half_height * aspect);
  camera.up_ = normalize(cross(camera.right_, forward)) * half_height;
  return camera;
}

}  // namespace bihrt
