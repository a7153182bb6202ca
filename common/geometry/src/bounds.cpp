// Bounding sphere, AABB and OBB of a shape, and the OBB-OBB distance lower bound.
#include "vigil/geometry/bounds.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>

namespace vigil::geometry {

namespace {

Obb box_of(const Vec3& half) {
  Obb o;
  o.half = half;
  return o;
}

Aabb aabb_of(const Vec3& half) { return Aabb{-half, half}; }

}  // namespace

ShapeBounds compute_bounds(const ConvexShape& s) {
  ShapeBounds b;
  const Scalar i = s.inflation();
  const Vec3& p = s.params();
  Vec3 half = Vec3::Zero();
  Scalar radius = 0.0;
  switch (s.core()) {
    case CoreKind::Point:
      half = Vec3::Constant(i);
      radius = i;
      break;
    case CoreKind::Segment:
      half = Vec3(i, i, p.z() + i);
      radius = p.z() + i;
      break;
    case CoreKind::Box:
      half = p + Vec3::Constant(i);
      radius = p.norm() + i;
      break;
    case CoreKind::Cylinder:
      half = Vec3(p.x() + i, p.x() + i, p.z() + i);
      radius = std::hypot(p.x(), p.z()) + i;
      break;
    case CoreKind::Frustum: {
      const Scalar r = std::max(p.x(), p.y());
      half = Vec3(r + i, r + i, p.z() + i);
      radius = std::max(std::hypot(p.x(), p.z()), std::hypot(p.y(), p.z())) + i;
      break;
    }
    case CoreKind::Hull: {
      const auto& v = s.hull_data()->vertices;
      Vec3 lo = v[0], hi = v[0];
      for (const Vec3& x : v) {
        lo = lo.cwiseMin(x);
        hi = hi.cwiseMax(x);
      }
      const Vec3 c = 0.5 * (lo + hi);
      Scalar r2 = 0.0;
      for (const Vec3& x : v) r2 = std::max(r2, (x - c).squaredNorm());
      b.sphere = {c, std::sqrt(r2) + i};
      b.aabb = {lo - Vec3::Constant(i), hi + Vec3::Constant(i)};
      // PCA box; keep the AABB when it is smaller.
      Vec3 mean = Vec3::Zero();
      for (const Vec3& x : v) mean += x;
      mean /= static_cast<Scalar>(v.size());
      Mat3 C = Mat3::Zero();
      for (const Vec3& x : v) C += (x - mean) * (x - mean).transpose();
      Eigen::SelfAdjointEigenSolver<Mat3> es(C);
      Mat3 R = es.eigenvectors();
      if (!R.allFinite() || std::abs(R.determinant()) < 0.5) R = Mat3::Identity();
      if (R.determinant() < 0) R.col(2) = -R.col(2);
      Vec3 plo = Vec3::Constant(std::numeric_limits<Scalar>::infinity()), phi = -plo;
      for (const Vec3& x : v) {
        const Vec3 q = R.transpose() * x;
        plo = plo.cwiseMin(q);
        phi = phi.cwiseMax(q);
      }
      const Vec3 phalf = 0.5 * (phi - plo) + Vec3::Constant(i);
      const Vec3 ahalf = 0.5 * (hi - lo) + Vec3::Constant(i);
      if (phalf.prod() < ahalf.prod()) {
        b.obb.R = R;
        b.obb.centre = R * (0.5 * (plo + phi));
        b.obb.half = phalf;
      } else {
        b.obb.R = Mat3::Identity();
        b.obb.centre = c;
        b.obb.half = ahalf;
      }
      return b;
    }
  }
  b.sphere = {Vec3::Zero(), radius};
  b.aabb = aabb_of(half);
  b.obb = box_of(half);
  return b;
}

Scalar obb_distance_lower_bound(const Obb& a, const Obb& b) noexcept {
  // Largest projected gap over the 15 SAT axes; every gap is a distance lower bound.
  const Vec3 t = b.centre - a.centre;
  const Mat3 Rab = a.R.transpose() * b.R;  // b's axes in a's frame
  const Mat3 absR = Rab.cwiseAbs();
  const Vec3 ta = a.R.transpose() * t;
  Scalar best = 0.0;
  for (int i = 0; i < 3; ++i) {  // a's axes
    const Scalar gap = std::abs(ta[i]) - a.half[i] - absR.row(i).dot(b.half);
    best = std::max(best, gap);
  }
  for (int j = 0; j < 3; ++j) {  // b's axes
    const Scalar gap = std::abs(ta.dot(Rab.col(j))) - absR.col(j).dot(a.half) - b.half[j];
    best = std::max(best, gap);
  }
  for (int i = 0; i < 3; ++i) {  // cross products, in a's frame
    for (int j = 0; j < 3; ++j) {
      const Vec3 L = Vec3::Unit(i).cross(Rab.col(j));
      const Scalar n = L.norm();
      if (n < 1e-9) continue;
      const Scalar ra = a.half.dot(L.cwiseAbs());
      const Scalar rb = b.half.dot((Rab.transpose() * L).cwiseAbs());
      const Scalar gap = (std::abs(ta.dot(L)) - ra - rb) / n;
      best = std::max(best, gap);
    }
  }
  return std::isfinite(best) ? best : 0.0;
}

}  // namespace vigil::geometry
