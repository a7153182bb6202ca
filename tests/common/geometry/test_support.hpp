// Shared helpers of the geometry tests: seeded random shapes and poses, surface residuals.
#pragma once

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "vigil/geometry/shape.hpp"

namespace vigil::geometry::testing {

/// Every unordered pair of shape kinds (21), for parameterised tests.
inline std::vector<std::pair<ShapeKind, ShapeKind>> all_kind_pairs() {
  std::vector<std::pair<ShapeKind, ShapeKind>> v;
  const ShapeKind ks[] = {ShapeKind::Sphere,  ShapeKind::Box,  ShapeKind::Cylinder,
                          ShapeKind::Capsule, ShapeKind::Cone, ShapeKind::Hull};
  for (int i = 0; i < 6; ++i) {
    for (int j = i; j < 6; ++j) v.emplace_back(ks[i], ks[j]);
  }
  return v;
}

/// Test name suffix of a kind pair: "Sphere_Box".
inline std::string kind_pair_name(const std::pair<ShapeKind, ShapeKind>& p) {
  return std::string(to_string(p.first)) + "_" + to_string(p.second);
}

inline Iso3 random_pose(std::mt19937_64& rng, Scalar extent) {
  std::normal_distribution<Scalar> n(0.0, 1.0);
  std::uniform_real_distribution<Scalar> u(-extent, extent);
  Quat q(n(rng), n(rng), n(rng), n(rng));
  q.normalize();
  Iso3 T = Iso3::Identity();
  T.linear() = q.toRotationMatrix();
  T.translation() = Vec3(u(rng), u(rng), u(rng));
  return T;
}

/// Random points on a random ellipsoid (all are hull vertices), plus some interior points.
inline std::vector<Vec3> random_cloud(std::mt19937_64& rng, int n, Scalar size) {
  std::normal_distribution<Scalar> g(0.0, 1.0);
  std::uniform_real_distribution<Scalar> u(0.3, 1.0);
  const Vec3 axes(size * u(rng), size * u(rng), size * u(rng));
  std::vector<Vec3> pts;
  for (int i = 0; i < n; ++i) {
    Vec3 d(g(rng), g(rng), g(rng));
    d.normalize();
    pts.push_back(d.cwiseProduct(axes));
    if (i % 4 == 0) pts.push_back(0.5 * u(rng) * d.cwiseProduct(axes));
  }
  return pts;
}

inline ConvexShape random_hull(std::mt19937_64& rng, int n, Scalar size) {
  auto h = ConvexShape::hull(random_cloud(rng, n, size));
  return h ? *h : ConvexShape::sphere(size);
}

inline ConvexShape random_shape(std::mt19937_64& rng, ShapeKind k,
                                const std::vector<ConvexShape>& hulls) {
  std::uniform_real_distribution<Scalar> u(0.02, 0.4);
  switch (k) {
    case ShapeKind::Sphere:
      return ConvexShape::sphere(u(rng));
    case ShapeKind::Box:
      return ConvexShape::box(Vec3(u(rng), u(rng), u(rng)));
    case ShapeKind::Cylinder:
      return ConvexShape::cylinder(u(rng), u(rng));
    case ShapeKind::Capsule:
      return ConvexShape::capsule(u(rng), u(rng));
    case ShapeKind::Cone:
      return ConvexShape::cone(u(rng), 0.0, u(rng));
    case ShapeKind::Hull:
      return hulls[std::uniform_int_distribution<std::size_t>(0, hulls.size() - 1)(rng)];
  }
  return ConvexShape::sphere(0.1);
}

/// Signed distance of a local point to the surface of the shape (0 on it). Exact for
/// primitives; for hulls the largest face-plane distance (exact inside and on the surface).
inline Scalar surface_residual(const ConvexShape& s, const Iso3& T, const Vec3& p_world) {
  const Vec3 p = T.inverse() * p_world;
  const Vec3& q = s.params();
  Scalar core = 0.0;
  switch (s.core()) {
    case CoreKind::Point:
      core = p.norm();
      break;
    case CoreKind::Segment: {
      const Scalar z = std::clamp(p.z(), -q.z(), q.z());
      core = (p - Vec3(0, 0, z)).norm();
      break;
    }
    case CoreKind::Box: {
      const Vec3 d = p.cwiseAbs() - q;
      core = d.cwiseMax(0.0).norm() + std::min(d.maxCoeff(), 0.0);
      break;
    }
    case CoreKind::Cylinder: {
      const Scalar dx = std::hypot(p.x(), p.y()) - q.x();
      const Scalar dz = std::abs(p.z()) - q.z();
      core = std::min(std::max(dx, dz), 0.0) + std::hypot(std::max(dx, 0.0), std::max(dz, 0.0));
      break;
    }
    case CoreKind::Frustum: {
      // Capped cone SDF (Inigo Quilez), axis z, half height h, bottom r1, top r2.
      const Scalar h = q.z(), r1 = q.x(), r2 = q.y();
      const Scalar qx = std::hypot(p.x(), p.y()), qy = p.z();
      const Scalar k1x = r2, k1y = h, k2x = r2 - r1, k2y = 2.0 * h;
      const Scalar cax = qx - std::min(qx, qy < 0.0 ? r1 : r2), cay = std::abs(qy) - h;
      const Scalar t =
          std::clamp(((k1x - qx) * k2x + (k1y - qy) * k2y) / (k2x * k2x + k2y * k2y), 0.0, 1.0);
      const Scalar cbx = qx - k1x + k2x * t, cby = qy - k1y + k2y * t;
      const Scalar sgn = (cbx < 0.0 && cay < 0.0) ? -1.0 : 1.0;
      core = sgn * std::sqrt(std::min(cax * cax + cay * cay, cbx * cbx + cby * cby));
      break;
    }
    case CoreKind::Hull: {
      const HullData& h = *s.hull_data();
      Scalar best = -std::numeric_limits<Scalar>::infinity();
      for (const auto& t : h.triangles) {
        const Vec3& a = h.vertices[t[0]];
        Vec3 n = (h.vertices[t[1]] - a).cross(h.vertices[t[2]] - a);
        const Scalar len = n.norm();
        if (len < 1e-14) continue;
        n /= len;
        best = std::max(best, n.dot(p - a));
      }
      core = best;
      break;
    }
  }
  return core - s.inflation();
}

/// Support of the inflated shape, hulls by brute force (independent of hill climbing).
inline Vec3 brute_support(const ConvexShape& s, const Vec3& d) {
  if (s.core() != CoreKind::Hull) {
    int hint = -1;
    return s.support(d, hint);
  }
  const auto& v = s.hull_data()->vertices;
  std::size_t best = 0;
  for (std::size_t i = 1; i < v.size(); ++i) {
    if (v[i].dot(d) > v[best].dot(d)) best = i;
  }
  const Scalar n = d.norm();
  return n > 0 ? Vec3(v[best] + (s.inflation() / n) * d) : v[best];
}

/// Certificate of a separated result: upper = |a - b| when both witnesses lie on the surfaces
/// (else +inf); lower = gap of the separating plane along the reported normal.
struct Certificate {
  Scalar lower, upper;
};
inline Certificate certify(const ConvexShape& a, const Iso3& Ta, const ConvexShape& b,
                           const Iso3& Tb, const Vec3& point_a, const Vec3& point_b,
                           const Vec3& normal_world, Scalar surface_tol = 1e-7) {
  Certificate c{-std::numeric_limits<Scalar>::infinity(), std::numeric_limits<Scalar>::infinity()};
  if (std::abs(surface_residual(a, Ta, point_a)) <= surface_tol &&
      std::abs(surface_residual(b, Tb, point_b)) <= surface_tol) {
    c.upper = (point_a - point_b).norm();
  }
  const Vec3 n = normal_world.normalized();
  const Scalar max_a = n.dot(Ta * brute_support(a, Ta.linear().transpose() * n));
  const Scalar min_b = n.dot(Tb * brute_support(b, Tb.linear().transpose() * -n));
  c.lower = min_b - max_a;
  return c;
}

}  // namespace vigil::geometry::testing
