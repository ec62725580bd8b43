// The watertight ray/triangle test of Woop, Benthin & Wald, "Watertight Ray/Triangle
// Intersection", JCGT 2(1), 2013.
//
// The ray is sheared so that it runs along +z through the origin; the triangle's 2D edge
// functions are then evaluated in that frame. Shared edges are evaluated identically from both
// triangles, so a ray through an edge or vertex of a closed mesh never slips through. Every
// strategy and the brute-force reference use this one test, so they agree on which triangle is
// hit, not only on the distance.
#pragma once

#include <cmath>

#include "bihrt/ray.hpp"
#include "bihrt/vec3.hpp"

namespace bihrt {

/// Per-ray constants of the test (sec. 3 of the paper).
struct WatertightRay {
  Vec3 origin;
  int kz = 2;                    ///< the dominant direction axis, which the shear maps to z
  float sx = 0, sy = 0, sz = 0;  ///< shear constants
  bool valid = false;            ///< false for a zero direction, which hits nothing
};

inline WatertightRay make_watertight_ray(const Ray& ray) {
  WatertightRay w;
  w.origin = ray.origin;
  const Vec3 d = ray.direction;
  w.kz = largest_axis(Vec3{std::fabs(d.x), std::fabs(d.y), std::fabs(d.z)});
  // The paper also swaps the other two axes when d[kz] < 0, to keep the winding for backface
  // culling. Without culling the swap only negates all three weights, which changes no answer.
  const int kx = (w.kz + 1) % 3, ky = (kx + 1) % 3;
  w.valid = d[w.kz] != 0.0f && is_finite(d);
  if (!w.valid) return w;
  w.sx = d[kx] / d[w.kz];
  w.sy = d[ky] / d[w.kz];
  w.sz = 1.0f / d[w.kz];
  return w;
}

/// A triangle hit at ray parameter t with barycentrics u (of b) and v (of c).
struct TriangleHit {
  float t, u, v;
};

namespace detail {

/// The test with the axis permutation fixed at compile time, so that every coordinate is a
/// plain load (the permutation is the same for all triangles of one ray).
template <int kZ>
bool intersect_triangle_permuted(const WatertightRay& r, const Vec3& a, const Vec3& b,
                                 const Vec3& c, float tmin, float tmax, TriangleHit& out) {
  constexpr int kX = (kZ + 1) % 3, kY = (kX + 1) % 3;
  const Vec3 ra = a - r.origin, rb = b - r.origin, rc = c - r.origin;
  const float az = ra.get<kZ>(), bz = rb.get<kZ>(), cz = rc.get<kZ>();
  const float ax = ra.get<kX>() - r.sx * az, ay = ra.get<kY>() - r.sy * az;
  const float bx = rb.get<kX>() - r.sx * bz, by = rb.get<kY>() - r.sy * bz;
  const float cx = rc.get<kX>() - r.sx * cz, cy = rc.get<kY>() - r.sy * cz;
  // Scaled barycentric weights of a, b and c: each is the 2D edge function of the opposite edge.
  float wa = cx * by - cy * bx;
  float wb = ax * cy - ay * cx;
  float wc = bx * ay - by * ax;
  // A weight of exactly zero may be a rounding artefact: redo it in double precision (sec. 4 of
  // the paper), which is exact for these products of floats.
  if (wa == 0.0f || wb == 0.0f || wc == 0.0f) {
    wa = static_cast<float>(double(cx) * double(by) - double(cy) * double(bx));
    wb = static_cast<float>(double(ax) * double(cy) - double(ay) * double(cx));
    wc = static_cast<float>(double(bx) * double(ay) - double(by) * double(ax));
  }
  if ((wa < 0.0f || wb < 0.0f || wc < 0.0f) && (wa > 0.0f || wb > 0.0f || wc > 0.0f)) return false;
  const float det = wa + wb + wc;
  if (det == 0.0f) return false;
  const float t = (wa * (r.sz * az) + wb * (r.sz * bz) + wc * (r.sz * cz)) / det;
  if (!(t > tmin && t < tmax)) return false;
  out = {t, wb / det, wc / det};
  return true;
}

}  // namespace detail

/// Intersects triangle (a, b, c) with the ray; returns true and fills `out` when it is hit at
/// t in the open interval (tmin, tmax). Both faces count.
inline bool intersect_triangle(const WatertightRay& r, const Vec3& a, const Vec3& b, const Vec3& c,
                               float tmin, float tmax, TriangleHit& out) {
  if (!r.valid) return false;
  switch (r.kz) {
    case 0:
      return detail::intersect_triangle_permuted<0>(r, a, b, c, tmin, tmax, out);
    case 1:
      return detail::intersect_triangle_permuted<1>(r, a, b, c, tmin, tmax, out);
    default:
      return detail::intersect_triangle_permuted<2>(r, a, b, c, tmin, tmax, out);
  }
}

}  // namespace bihrt
