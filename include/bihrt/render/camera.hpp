// PinholeCamera: one primary ray through the centre of each pixel, and auto-framing of a scene.
//
// The camera is fixed for a whole animation: auto-framing looks at the union of all keyframes'
// bounds (Animation::union_bounds), so every frame of the animation stays in view and frames of
// one animation can be compared pixel for pixel.
#pragma once

#include "bihrt/bbox.hpp"
#include "bihrt/ray.hpp"
#include "bihrt/result.hpp"
#include "bihrt/vec3.hpp"

namespace bihrt {

/// Where the camera is and where it looks, as the command line gives it.
struct CameraSpec {
  Vec3 eye{0.0f, 0.0f, 5.0f};
  Vec3 look_at{0.0f, 0.0f, 0.0f};
  Vec3 up{0.0f, 1.0f, 0.0f};
  float fov_degrees = 40.0f;  ///< vertical field of view; the horizontal one follows the aspect
};

/// A 3/4 view from the front (+z) and slightly above (+y) whose bounding sphere of `bounds` just
/// fits the narrower of the two fields of view, moved back `view_distance` times as far.
CameraSpec frame_bounds(const BBox& bounds, float aspect, float view_distance = 1.0f,
                        float fov_degrees = CameraSpec{}.fov_degrees);

class PinholeCamera {
 public:
  /// Errors: a size that is not positive, a field of view outside (0, 180), eye equal to
  /// look_at, or up parallel to the view direction.
  static Result<PinholeCamera> create(const CameraSpec& spec, int width, int height);

  /// The ray from the eye through the centre of pixel (x, y), y = 0 being the top row. The
  /// direction is normalised, so hit distances are in scene units.
  Ray primary_ray(int x, int y, float time) const {
    Ray ray;
    ray.origin = spec_.eye;
    ray.direction = direction(x, y);
    ray.time = time;
    return ray;
  }
  /// primary_ray(x, y).direction. Inline and branch-free, so that a loop over pixels computes
  /// several pixels' square roots and divisions in one instruction.
  Vec3 direction(int x, int y) const {
    const float sx = (2.0f * (static_cast<float>(x) + 0.5f)) * inv_width_ - 1.0f;
    const float sy = 1.0f - (2.0f * (static_cast<float>(y) + 0.5f)) * inv_height_;
    return normalize(forward_ + sx * right_ + sy * up_);
  }

  /// primary_ray() of the 16 pixels [x0, x0 + 4) x [y0, y0 + 4), row by row, into out[0, 16):
  /// the same floats, computed 16 at a time as wide as the CPU allows (pixel_batches.hpp), the
  /// square roots and divisions of several pixels in one instruction. One pixel at a time,
  /// those two held up
  /// about 6 cycles a ray, a third of the tracing of a frame at 800x800 in which most rays miss
  /// the mesh (Ben's).
  void primary_rays_4x4(int x0, int y0, float time, Ray* out) const;

  const CameraSpec& spec() const { return spec_; }
  int width() const { return width_; }
  int height() const { return height_; }
  /// Unit vectors of the camera frame: view direction, image right, image up.
  Vec3 forward() const { return forward_; }
  Vec3 right() const { return normalize(right_); }
  Vec3 up() const { return normalize(up_); }

 private:
  PinholeCamera() = default;

  CameraSpec spec_;
  int width_ = 0;
  int height_ = 0;
  float inv_width_ = 0.0f;
  float inv_height_ = 0.0f;
  Vec3 forward_;  // unit
  Vec3 right_;    // scaled to the half-width of the image plane at distance 1
  Vec3 up_;       // scaled to the half-height of the image plane at distance 1
};

}  // namespace bihrt
