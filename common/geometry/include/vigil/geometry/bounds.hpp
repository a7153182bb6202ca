// Bounding volumes of a shape, computed once in its own frame (paper's hybrid approach).
#pragma once

#include "vigil/core/types.hpp"
#include "vigil/geometry/shape.hpp"

namespace vigil::geometry {

struct BoundingSphere {
  Vec3 centre = Vec3::Zero();  ///< shape frame; m
  Scalar radius = 0.0;         ///< m
};

struct Aabb {
  Vec3 min = Vec3::Zero(), max = Vec3::Zero();  ///< shape frame; m
};

/// Oriented box: centre and axes (columns of R) in the shape frame, half extents along them.
struct Obb {
  Vec3 centre = Vec3::Zero();
  Mat3 R = Mat3::Identity();
  Vec3 half = Vec3::Zero();
};

/// All three, enclosing the shape including its inflation.
struct ShapeBounds {
  BoundingSphere sphere;
  Aabb aabb;
  Obb obb;
};

/// Computes enclosing bounds. Hulls: sphere from the AABB centre (tight radius), OBB the
/// smaller of the AABB and a PCA box. Primitives: exact boxes.
[[nodiscard]] ShapeBounds compute_bounds(const ConvexShape& shape);

/// Lower bound of the distance between two posed OBBs (largest gap over the 15 separating
/// axes; 0 when they overlap). `a`, `b` are the OBBs posed in the world. Never NaN.
[[nodiscard]] Scalar obb_distance_lower_bound(const Obb& a, const Obb& b) noexcept;

/// OBB posed in the world: centre and axes transformed, half extents unchanged.
[[nodiscard]] inline Obb transform(const Iso3& T, const Obb& o) noexcept {
  Obb r;
  r.centre = T * o.centre;
  r.R = T.linear() * o.R;
  r.half = o.half;
  return r;
}

}  // namespace vigil::geometry
