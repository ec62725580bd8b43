#include "bihrt/animation.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>
#include <algorithm>
#include <cmath>

namespace bihrt {

namespace {

Result<void> validate(std::span<const Face> faces, const std::vector<std::vector<Vec3>>& keyframes,
                      const std::vector<std::vector<Vec3>>& normals) {
  if (keyframes.empty()) return Error{"animation has no keyframe"};
  if (faces.empty()) return Error{"animation has no triangle"};
  const std::size_t vertex_count = keyframes.front().size();
  for (std::size_t k = 0; k < keyframes.size(); ++k) {
    if (keyframes[k].size() != vertex_count)
      return Error{"keyframe " + std::to_string(k) + " has " + std::to_string(keyframes[k].size()) +
                   " vertices, keyframe 0 has " + std::to_string(vertex_count)};
    for (std::size_t i = 0; i < vertex_count; ++i)
      if (!is_finite(keyframes[k][i]))
        return Error{"keyframe " + std::to_string(k) + ", vertex " + std::to_string(i) +
                     ": coordinate is not finite"};
  }
  for (std::size_t f = 0; f < faces.size(); ++f)
    for (std::uint32_t index : faces[f])
      if (index >= vertex_count)
        return Error{"triangle " + std::to_string(f) + ": vertex index " + std::to_string(index) +
                     " out of range (" + std::to_string(vertex_count) + " vertices)"};
  if (!normals.empty()) {
    if (normals.size() != keyframes.size())
      return Error{"normals given for " + std::to_string(normals.size()) + " of " +
                   std::to_string(keyframes.size()) + " keyframes"};
    for (std::size_t k = 0; k < normals.size(); ++k)
      if (normals[k].size() != vertex_count)
        return Error{"keyframe " + std::to_string(k) + " has " + std::to_string(normals[k].size()) +
                     " normals for " + std::to_string(vertex_count) + " vertices"};
  }
  return {};
}

bool every_vertex_in_a_face(std::span<const Face> faces, std::size_t vertex_count) {
  std::vector<bool> used(vertex_count, false);
  for (const Face& f : faces)
    for (std::uint32_t index : f) used[index] = true;
  return std::find(used.begin(), used.end(), false) == used.end();
}

}  // namespace

std::vector<Vec3> compute_vertex_normals(std::span<const Face> faces,
                                         std::span<const Vec3> positions) {
  std::vector<Vec3> normals(positions.size(), Vec3{0.0f});
  for (const Face& f : faces) {
    // The unnormalised cross product weights each face by its area.
    const Vec3 n = cross(positions[f[1]] - positions[f[0]], positions[f[2]] - positions[f[0]]);
    for (std::uint32_t index : f) normals[index] += n;
  }
  for (Vec3& n : normals) n = normalize(n);
  return normals;
}

Result<Animation> Animation::create(std::vector<Face> faces,
                                    std::vector<std::vector<Vec3>> keyframes,
                                    std::vector<std::vector<Vec3>> normals) {
  if (auto valid = validate(faces, keyframes, normals); !valid) return valid.error();
  Animation animation;
  animation.input_normals_ = !normals.empty();
  animation.uses_every_vertex_ = every_vertex_in_a_face(faces, keyframes.front().size());
  if (normals.empty()) {
    normals.reserve(keyframes.size());
    for (const auto& positions : keyframes)
      normals.push_back(compute_vertex_normals(faces, positions));
  }
  animation.faces_ = std::move(faces);
  animation.keyframes_ = std::move(keyframes);
  animation.normals_ = std::move(normals);
  return animation;
}

KeyframeTime Animation::locate(float time) const {
  if (keyframes_.size() == 1 || !(time > 0.0f)) return {0, 0.0f};
  const float last = duration();
  if (time >= last) return {static_cast<std::uint32_t>(keyframes_.size() - 2), 1.0f};
  const auto pair = static_cast<std::uint32_t>(time);
  return {pair, time - static_cast<float>(pair)};
}

BBox Animation::blend_positions(float time, std::span<Vec3> out) const {
  const KeyframeTime at = locate(time);
  const auto a = pair_start(at.pair), b = pair_end(at.pair);
  // Blending is a per-frame cost of every rebuilding strategy: spread it over the cores.
  return tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, out.size(), 8192), BBox{},
      [&](const auto& r, BBox box) {
        for (std::size_t i = r.begin(); i < r.end(); ++i)
          box.extend(out[i] = lerp(a[i], b[i], at.t));
        return box;
      },
      [](BBox x, const BBox& y) { return x.extend(y); });
}

void Animation::blend_normals(float time, std::span<Vec3> out) const {
  const KeyframeTime at = locate(time);
  // Every frame's shading waits for it (a normalize per vertex): spread it over the cores too.
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, out.size(), 8192), [&](const auto& r) {
    for (std::size_t i = r.begin(); i < r.end(); ++i)
      out[i] = blended_normal(static_cast<std::uint32_t>(i), at);
  });
}

Vec3 Animation::blended_normal(std::uint32_t vertex, KeyframeTime at) const {
  const auto& a = normals_[at.pair];
  const auto& b = normals_[keyframes_.size() > 1 ? at.pair + 1 : at.pair];
  return normalize(lerp(a[vertex], b[vertex], at.t));
}

BBox Animation::keyframe_bounds(std::size_t k) const {
  BBox box;
  for (const Vec3& p : keyframes_[k]) box.extend(p);
  return box;
}

BBox Animation::union_bounds() const {
  BBox box;
  for (std::size_t k = 0; k < keyframes_.size(); ++k) box.extend(keyframe_bounds(k));
  return box;
}

MotionStats Animation::motion_stats() const {
  MotionStats stats;
  const double diagonal = union_bounds().diagonal();
  if (keyframes_.size() < 2 || diagonal == 0.0) return stats;
  double sum = 0.0;
  for (std::size_t k = 0; k + 1 < keyframes_.size(); ++k)
    for (std::size_t i = 0; i < vertex_count(); ++i) {
      const double step = length(keyframes_[k + 1][i] - keyframes_[k][i]);
      sum += step;
      stats.max_step = std::max(stats.max_step, step);
    }
  stats.mean_step = sum / double((keyframes_.size() - 1) * vertex_count()) / diagonal;
  stats.max_step /= diagonal;
  return stats;
}

}  // namespace bihrt
