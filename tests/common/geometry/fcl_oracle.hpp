// FCL as an independent oracle (tests and benchmarks only): same shapes, same poses.
#pragma once

#include <memory>
#include <vector>

#include <fcl/fcl.h>

#include "vigil/geometry/shape.hpp"

namespace vigil::geometry::oracle {

/// FCL geometry of the same convex set (hulls as fcl::Convex with their triangles; sphere and
/// capsule radii already include the margin; other margins are not representable: callers
/// use margin 0 for those).
inline std::shared_ptr<fcl::CollisionGeometryd> to_fcl(const ConvexShape& s) {
  const Vec3& p = s.params();
  const Scalar m = s.inflation();
  switch (s.kind()) {
    case ShapeKind::Sphere:
      return std::make_shared<fcl::Sphered>(m);
    case ShapeKind::Capsule:
      return std::make_shared<fcl::Capsuled>(m, 2.0 * p.z());
    case ShapeKind::Box:
      return std::make_shared<fcl::Boxd>(2.0 * p);
    case ShapeKind::Cylinder:
      return std::make_shared<fcl::Cylinderd>(p.x(), 2.0 * p.z());
    case ShapeKind::Cone:
      return std::make_shared<fcl::Coned>(p.x(), 2.0 * p.z());
    case ShapeKind::Hull: {
      const HullData& h = *s.hull_data();
      auto verts =
          std::make_shared<std::vector<fcl::Vector3d>>(h.vertices.begin(), h.vertices.end());
      auto faces = std::make_shared<std::vector<int>>();
      faces->reserve(h.triangles.size() * 4);
      for (const auto& t : h.triangles) {
        faces->push_back(3);
        for (auto i : t) faces->push_back(static_cast<int>(i));
      }
      std::shared_ptr<fcl::Convexd> c;
      try {
        // Validation lets FCL walk the vertex graph (its own fast support search).
        c = std::make_shared<fcl::Convexd>(verts, static_cast<int>(h.triangles.size()), faces,
                                           true);
      } catch (...) {
        c = std::make_shared<fcl::Convexd>(verts, static_cast<int>(h.triangles.size()), faces,
                                           false);
      }
      c->computeLocalAABB();
      return c;
    }
  }
  return nullptr;
}

/// FCL signed distance (negative only when enable_signed_distance finds one).
inline double fcl_distance(const fcl::CollisionObjectd& a, const fcl::CollisionObjectd& b,
                           fcl::GJKSolverType solver = fcl::GST_INDEP) {
  fcl::DistanceRequestd req;
  req.enable_nearest_points = false;
  req.gjk_solver_type = solver;
  req.distance_tolerance = 1e-8;
  fcl::DistanceResultd res;
  fcl::distance(&a, &b, req, res);
  return res.min_distance;
}

inline bool fcl_collide(const fcl::CollisionObjectd& a, const fcl::CollisionObjectd& b,
                        fcl::GJKSolverType solver = fcl::GST_INDEP) {
  fcl::CollisionRequestd req;
  req.gjk_solver_type = solver;
  fcl::CollisionResultd res;
  return fcl::collide(&a, &b, req, res) > 0;
}

inline fcl::Transform3d to_fcl(const Iso3& T) {
  fcl::Transform3d t = fcl::Transform3d::Identity();
  t.linear() = T.linear();
  t.translation() = T.translation();
  return t;
}

}  // namespace vigil::geometry::oracle
