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

/// Per-ray constants of the test, computed once per ray (sec. 3 of the paper).
struct WatertightRay {
  Vec3 origin;
  int kx = 0, ky = 1, kz = 2;    ///< permutation making z the dominant direction axis
  float sx = 0, sy = 0, sz = 0;  ///< shear constants
  bool valid = false;            ///< false for a zero direction, which hits nothing
};

inline WatertightRay make_watertight_ray(const Ray& ray) {
  WatertightRay w;
  w.origin = ray.origin;
  const Vec3 d = ray.direction;
  const Vec3 a{std::fabs(d.x), std::fabs(d.y), std::fabs(d.z)};
  w.kz = largest_axis(a);
  w.kx = (w.kz + 1) % 3;
  w.ky = (w.kx + 1) % 3;
  // Swapping keeps the winding so that the sign test below does not depend on the direction.
  if (d[w.kz] < 0.0f) std::swap(w.kx, w.ky);
  w.valid = d[w.kz] != 0.0f && is_finite(d);
  if (!w.valid) return w;
  w.sx = d[w.kx] / d[w.kz];
  w.sy = d[w.ky] / d[w.kz];
  w.sz = 1.0f / d[w.kz];
  return w;
}

/// A triangle hit at ray parameter t with barycentrics u (of b) and v (of c).
struct TriangleHit {
  float t, u, v;
};

/// Intersects triangle (a, b, c) with the ray; returns true and fills `out` when it is hit at
/// t in the open interval (tmin, tmax). Both faces count.
inline bool intersect_triangle(const WatertightRay& r, const Vec3& a, const Vec3& b, const Vec3& c,
                               float tmin, float tmax, TriangleHit& out) {
  if (!r.valid) return false;
  const Vec3 ra = a - r.origin, rb = b - r.origin, rc = c - r.origin;
  const float ax = ra[r.kx] - r.sx * ra[r.kz], ay = ra[r.ky] - r.sy * ra[r.kz];
  const float bx = rb[r.kx] - r.sx * rb[r.kz], by = rb[r.ky] - r.sy * rb[r.kz];
  const float cx = rc[r.kx] - r.sx * rc[r.kz], cy = rc[r.ky] - r.sy * rc[r.kz];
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
  const float az = r.sz * ra[r.kz], bz = r.sz * rb[r.kz], cz = r.sz * rc[r.kz];
  const float t = (wa * az + wb * bz + wc * cz) / det;
  if (!(t > tmin && t < tmax)) return false;
  out = {t, wb / det, wc / det};
  return true;
}

}  // namespace bihrt
