#include "test_scenes.hpp"

#include <array>
#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>
#include <utility>

namespace bihrt::test {

namespace {

Animation must(Result<Animation> result) {
  if (!result) throw std::runtime_error(result.error().message);
  return std::move(result).value();
}

}  // namespace

Animation make_cube(std::size_t keyframes, Vec3 offset) {
  const std::vector<Vec3> corners = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},
                                     {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
  std::vector<Face> faces = {{0, 2, 1}, {0, 3, 2}, {4, 5, 6}, {4, 6, 7}, {0, 1, 5}, {0, 5, 4},
                             {3, 6, 2}, {3, 7, 6}, {0, 4, 7}, {0, 7, 3}, {1, 2, 6}, {1, 6, 5}};
  std::vector<std::vector<Vec3>> frames;
  for (std::size_t k = 0; k < keyframes; ++k) {
    std::vector<Vec3> moved = corners;
    for (Vec3& p : moved) p += offset * float(k);
    frames.push_back(moved);
  }
  return must(Animation::create(std::move(faces), std::move(frames)));
}

Animation make_sphere(int rings, int segments, float radius, std::size_t keyframes) {
  std::vector<Vec3> vertices;
  vertices.push_back({0, 0, radius});
  for (int r = 1; r < rings; ++r) {
    const float theta = std::numbers::pi_v<float> * float(r) / float(rings);
    for (int s = 0; s < segments; ++s) {
      const float phi = 2 * std::numbers::pi_v<float> * float(s) / float(segments);
      vertices.push_back({radius * std::sin(theta) * std::cos(phi),
                          radius * std::sin(theta) * std::sin(phi), radius * std::cos(theta)});
    }
  }
  vertices.push_back({0, 0, -radius});
  const auto ring_vertex = [&](int r, int s) {
    return std::uint32_t(1 + (r - 1) * segments + (s % segments));
  };
  const auto south = std::uint32_t(vertices.size() - 1);
  std::vector<Face> faces;
  for (int s = 0; s < segments; ++s) faces.push_back({0, ring_vertex(1, s), ring_vertex(1, s + 1)});
  for (int r = 1; r + 1 < rings; ++r)
    for (int s = 0; s < segments; ++s) {
      faces.push_back({ring_vertex(r, s), ring_vertex(r + 1, s), ring_vertex(r + 1, s + 1)});
      faces.push_back({ring_vertex(r, s), ring_vertex(r + 1, s + 1), ring_vertex(r, s + 1)});
    }
  for (int s = 0; s < segments; ++s)
    faces.push_back({ring_vertex(rings - 1, s), south, ring_vertex(rings - 1, s + 1)});
  // Later keyframes breathe: a uniform scale keeps the mesh closed.
  std::vector<std::vector<Vec3>> frames;
  for (std::size_t k = 0; k < keyframes; ++k) {
    std::vector<Vec3> scaled = vertices;
    for (Vec3& p : scaled) p *= 1.0f + 0.1f * float(k % 3);
    frames.push_back(scaled);
  }
  return must(Animation::create(std::move(faces), std::move(frames)));
}

Animation make_triangle_soup(std::size_t count, std::size_t keyframes, float motion,
                             std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> unit(-1.0f, 1.0f);
  std::vector<Vec3> base;
  std::vector<Face> faces;
  for (std::size_t i = 0; i < count; ++i) {
    const Vec3 center{unit(rng), unit(rng), unit(rng)};
    for (int v = 0; v < 3; ++v)
      base.push_back(center + Vec3{unit(rng), unit(rng), unit(rng)} * 0.1f);
    const auto first = std::uint32_t(3 * i);
    faces.push_back({first, first + 1, first + 2});
  }
  std::vector<std::vector<Vec3>> frames;
  for (std::size_t k = 0; k < keyframes; ++k) {
    std::vector<Vec3> moved = base;
    if (k > 0)
      for (Vec3& p : moved) p += Vec3{unit(rng), unit(rng), unit(rng)} * motion;
    frames.push_back(moved);
  }
  return must(Animation::create(std::move(faces), std::move(frames)));
}

Animation make_mostly_still(std::size_t keyframes) {
  const Animation sphere = make_sphere(12, 16);
  const Animation soup = make_triangle_soup(60, keyframes, 0.3f, 11);
  std::vector<std::vector<Vec3>> positions(keyframes);
  for (std::size_t k = 0; k < keyframes; ++k)
    positions[k].assign(sphere.keyframe(0).begin(), sphere.keyframe(0).end());
  // A moving copy of still triangle `of`: its own vertices, equal to the still ones at
  // keyframe 0 and moving away after.
  const auto moving_copy = [&](std::uint32_t of) {
    const Face& still = sphere.faces()[of];
    const auto first = static_cast<std::uint32_t>(positions[0].size());
    for (std::size_t k = 0; k < keyframes; ++k)
      for (int c = 0; c < 3; ++c)
        positions[k].push_back(sphere.keyframe(0)[still[c]] + Vec3{0.0f, 0.0f, 0.05f * float(k)});
    return Face{first, first + 1, first + 2};
  };
  std::vector<Face> faces = {moving_copy(7)};
  faces.insert(faces.end(), sphere.faces().begin(), sphere.faces().end());
  const auto offset = static_cast<std::uint32_t>(positions[0].size());
  for (const Face& f : soup.faces()) faces.push_back({f[0] + offset, f[1] + offset, f[2] + offset});
  for (std::size_t k = 0; k < keyframes; ++k)
    positions[k].insert(positions[k].end(), soup.keyframe(k).begin(), soup.keyframe(k).end());
  faces.push_back(moving_copy(100));  // still index 101: between the copy's own two names
  return must(Animation::create(std::move(faces), std::move(positions)));
}

std::vector<Ray> make_tie_rays(const Animation& mostly_still) {
  std::vector<Ray> rays;
  for (const Face& f : {mostly_still.faces().front(), mostly_still.faces().back()}) {
    const auto p = mostly_still.keyframe(0);
    const Vec3 centre = (p[f[0]] + p[f[1]] + p[f[2]]) * (1.0f / 3.0f);
    for (int i = 0; i < 20; ++i)
      rays.push_back(
          Ray{Vec3{0.0f, 0.0f, 0.0f},
              centre * (1.0f + 0.001f * float(i)) + Vec3{0.0f, 0.002f * float(i % 3), 0.0f}, 0.0f,
              kInfinity});
  }
  return rays;
}

Animation make_flying_triangles(std::size_t count, std::size_t keyframes, float distance,
                                std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> unit(-1.0f, 1.0f);
  std::vector<Face> faces;
  std::vector<std::vector<Vec3>> frames(keyframes);
  for (std::size_t i = 0; i < count; ++i) {
    Vec3 center{unit(rng), unit(rng), unit(rng)};
    std::array<Vec3, 3> corners;
    for (Vec3& c : corners) c = Vec3{unit(rng), unit(rng), unit(rng)} * 0.1f;
    for (std::size_t k = 0; k < keyframes; ++k) {
      for (const Vec3& c : corners) frames[k].push_back(center + c);
      center += Vec3{unit(rng), unit(rng), unit(rng)} * distance;
    }
    const auto first = std::uint32_t(3 * i);
    faces.push_back({first, first + 1, first + 2});
  }
  return must(Animation::create(std::move(faces), std::move(frames)));
}

std::vector<Ray> make_test_rays(const Animation& animation, float time, std::size_t count,
                                std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  const BBox box = animation.union_bounds();
  const Vec3 extent = box.extent();
  const float diagonal = std::max(box.diagonal(), 1e-30f);
  std::vector<Vec3> positions(animation.vertex_count());
  animation.blend_positions(time, positions);
  const auto point_in_box = [&](float margin) {
    return box.min - extent * margin +
           extent * (1.0f + 2.0f * margin) * Vec3{unit(rng), unit(rng), unit(rng)};
  };
  const auto point_outside = [&] {
    const Vec3 dir = normalize(Vec3{unit(rng) - 0.5f, unit(rng) - 0.5f, unit(rng) - 0.5f});
    return box.center() + dir * diagonal * 1.5f;
  };
  std::vector<Ray> rays;
  rays.reserve(count);
  for (std::size_t i = 0; i < count; ++i) {
    Ray ray;
    const auto faces = animation.faces();
    const Face& f = faces[rng() % faces.size()];
    switch (i % 5) {
      case 0:  // from outside towards a point of the box
        ray.origin = point_outside();
        ray.direction = point_in_box(0.0f) - ray.origin;
        break;
      case 1:  // starting inside the bounds, in any direction
        ray.origin = point_in_box(0.0f);
        ray.direction = Vec3{unit(rng) - 0.5f, unit(rng) - 0.5f, unit(rng) - 0.5f};
        break;
      case 2:  // exactly at a vertex
        ray.origin = point_outside();
        ray.direction = positions[f[rng() % 3]] - ray.origin;
        break;
      case 3:  // exactly at an edge midpoint
        ray.origin = point_outside();
        ray.direction = (positions[f[0]] + positions[f[1]]) * 0.5f - ray.origin;
        break;
      default: {  // axis-parallel, with two direction components exactly zero
        ray.origin = point_in_box(0.1f);
        const int axis = int(rng() % 3);
        ray.origin[axis] =
            unit(rng) < 0.5f ? box.min[axis] - extent[axis] : box.max[axis] + extent[axis];
        ray.direction = Vec3{0.0f};
        ray.direction[axis] = ray.origin[axis] < box.min[axis] ? 1.0f : -1.0f;
        break;
      }
    }
    rays.push_back(ray);
  }
  return rays;
}

std::vector<Ray> make_interval_rays(const std::vector<Ray>& rays, const std::vector<Hit>& hits,
                                    std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  const auto below = [](float t) { return std::nextafter(t, -kInfinity); };
  const auto above = [](float t) { return std::nextafter(t, kInfinity); };
  std::vector<Ray> segments;
  segments.reserve(rays.size() * 6);
  for (std::size_t i = 0; i < rays.size(); ++i) {
    Ray ray = rays[i];
    if (!hits[i].found()) {
      // A random finite window; the ray may still hit inside it (beyond nothing it missed).
      ray.tmin = unit(rng);
      ray.tmax = ray.tmin + 10.0f * unit(rng);
      segments.push_back(ray);
      continue;
    }
    const float t = hits[i].t;
    const float start = 0.5f * t * unit(rng);  // somewhere before the hit, above zero mostly
    for (const auto& [tmin, tmax] :
         {std::pair{start, below(t)}, std::pair{start, t}, std::pair{start, above(t)},
          std::pair{t, kInfinity}, std::pair{below(below(t)), above(above(t))},
          std::pair{below(t), 2.0f * t + 1.0f}}) {
      ray.tmin = tmin;
      ray.tmax = tmax;
      segments.push_back(ray);
    }
  }
  return segments;
}

std::vector<float> make_mixed_times(const Animation& animation, std::size_t count,
                                    std::uint32_t seed) {
  std::mt19937 rng(seed);
  const float last = animation.duration();
  std::uniform_real_distribution<float> anywhere(0.0f, last);
  std::vector<float> boundaries = {0.0f, last, std::nextafter(last, 0.0f)};
  for (float k = 1.0f; k < last; k += 1.0f)
    boundaries.insert(boundaries.end(), {k, std::nextafter(k, 0.0f), std::nextafter(k, last)});
  std::vector<float> times(count);
  for (std::size_t i = 0; i < count; ++i)
    times[i] = i % 3 == 0 ? boundaries[rng() % boundaries.size()] : anywhere(rng);
  return times;
}

}  // namespace bihrt::test
