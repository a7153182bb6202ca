// Shape factories and support functions.
#include "vigil/geometry/shape.hpp"

#include <algorithm>
#include <cmath>

namespace vigil::geometry {

const char* to_string(ShapeKind k) noexcept {
  switch (k) {
    case ShapeKind::Sphere:
      return "sphere";
    case ShapeKind::Box:
      return "box";
    case ShapeKind::Cylinder:
      return "cylinder";
    case ShapeKind::Capsule:
      return "capsule";
    case ShapeKind::Cone:
      return "cone";
    case ShapeKind::Hull:
      return "hull";
  }
  return "unknown";
}

const char* to_string(GeometryError e) noexcept {
  switch (e) {
    case GeometryError::FileNotFound:
      return "FileNotFound";
    case GeometryError::MeshParse:
      return "MeshParse";
    case GeometryError::MeshEmpty:
      return "MeshEmpty";
    case GeometryError::UnknownFormat:
      return "UnknownFormat";
    case GeometryError::HullFailed:
      return "HullFailed";
    case GeometryError::TooManyVertices:
      return "TooManyVertices";
    case GeometryError::InvalidShape:
      return "InvalidShape";
    case GeometryError::TooManyBodies:
      return "TooManyBodies";
    case GeometryError::TooManyPairs:
      return "TooManyPairs";
    case GeometryError::BadLink:
      return "BadLink";
    case GeometryError::UnknownPair:
      return "UnknownPair";
    case GeometryError::BadThresholds:
      return "BadThresholds";
    case GeometryError::StartPoseInCollision:
      return "StartPoseInCollision";
  }
  return "unknown";
}

namespace {
bool good(Scalar x) { return std::isfinite(x) && x >= 0.0; }
}  // namespace

ConvexShape ConvexShape::make(ShapeKind k, CoreKind c, const Vec3& p, Scalar inflation,
                              Scalar margin) {
  ConvexShape s;
  s.kind_ = k;
  s.core_ = c;
  s.p_ = p;
  s.inflation_ = inflation;
  s.margin_ = margin;
  s.valid_ = good(p.x()) && good(p.y()) && good(p.z()) && good(inflation) && good(margin);
  s.scale_ = p.cwiseAbs().maxCoeff() + inflation;
  if (!(s.scale_ > 0.0)) s.scale_ = 1e-3;  // a point: tolerances still need a length
  return s;
}

ConvexShape ConvexShape::sphere(Scalar radius, Scalar margin) {
  auto s = make(ShapeKind::Sphere, CoreKind::Point, Vec3::Zero(), radius + margin, margin);
  s.valid_ = s.valid_ && good(radius);
  return s;
}

ConvexShape ConvexShape::box(const Vec3& size, Scalar margin) {
  return make(ShapeKind::Box, CoreKind::Box, 0.5 * size, margin, margin);
}

ConvexShape ConvexShape::cylinder(Scalar radius, Scalar length, Scalar margin) {
  return make(ShapeKind::Cylinder, CoreKind::Cylinder, Vec3(radius, radius, 0.5 * length), margin,
              margin);
}

ConvexShape ConvexShape::capsule(Scalar radius, Scalar length, Scalar margin) {
  auto s = make(ShapeKind::Capsule, CoreKind::Segment, Vec3(0, 0, 0.5 * length), radius + margin,
                margin);
  s.valid_ = s.valid_ && good(radius);
  return s;
}

ConvexShape ConvexShape::cone(Scalar radius_bottom, Scalar radius_top, Scalar length,
                              Scalar margin) {
  return make(ShapeKind::Cone, CoreKind::Frustum, Vec3(radius_bottom, radius_top, 0.5 * length),
              margin, margin);
}

Vec3 ConvexShape::hull_support(const Vec3& d, int& hint) const noexcept {
  const HullData& h = *hull_;
  const auto n = static_cast<int>(h.vertices.size());
  const Vec3* v = h.vertices.data();
  if (n <= static_cast<int>(kHillClimbMinVertices) || h.neighbours.empty()) {
    int best = 0;
    Scalar best_dot = v[0].dot(d);
    for (int i = 1; i < n; ++i) {
      const Scalar s = v[i].dot(d);
      if (s > best_dot) {
        best_dot = s;
        best = i;
      }
    }
    hint = best;
    return v[best];
  }
  // Hill climbing on the vertex graph of a convex polytope reaches the global maximum of a
  // linear function. Each move strictly increases the dot product, so at most n moves.
  int cur = (hint >= 0 && hint < n) ? hint : 0;
  Scalar cur_dot = v[cur].dot(d);
  const std::uint32_t* off = h.neighbour_offset.data();
  const std::uint32_t* nb = h.neighbours.data();
  for (int step = 0; step < n; ++step) {
    int next = cur;
    for (std::uint32_t k = off[cur]; k < off[cur + 1]; ++k) {
      const int j = static_cast<int>(nb[k]);
      const Scalar s = v[j].dot(d);
      if (s > cur_dot) {
        cur_dot = s;
        next = j;
      }
    }
    if (next == cur) break;
    cur = next;
  }
  hint = cur;
  return v[cur];
}

Vec3 ConvexShape::support_core(const Vec3& d, int& hint) const noexcept {
  switch (core_) {
    case CoreKind::Point:
      return Vec3::Zero();
    case CoreKind::Segment:
      return Vec3(0, 0, d.z() >= 0 ? p_.z() : -p_.z());
    case CoreKind::Box:
      return Vec3(d.x() >= 0 ? p_.x() : -p_.x(), d.y() >= 0 ? p_.y() : -p_.y(),
                  d.z() >= 0 ? p_.z() : -p_.z());
    case CoreKind::Cylinder: {
      const Scalar r2 = d.x() * d.x() + d.y() * d.y();
      const Scalar z = d.z() >= 0 ? p_.z() : -p_.z();
      if (r2 <= 0.0) return Vec3(0, 0, z);
      const Scalar k = p_.x() / std::sqrt(r2);
      return Vec3(k * d.x(), k * d.y(), z);
    }
    case CoreKind::Frustum: {
      // Convex hull of two circles: the better of the two rim support points.
      const Scalar rn = std::sqrt(d.x() * d.x() + d.y() * d.y());
      const Scalar bottom = p_.x() * rn - p_.z() * d.z();
      const Scalar top = p_.y() * rn + p_.z() * d.z();
      const bool use_top = top > bottom;
      const Scalar r = use_top ? p_.y() : p_.x();
      const Scalar z = use_top ? p_.z() : -p_.z();
      if (rn <= 0.0) return Vec3(0, 0, z);
      const Scalar k = r / rn;
      return Vec3(k * d.x(), k * d.y(), z);
    }
    case CoreKind::Hull:
      return hull_support(d, hint);
  }
  return Vec3::Zero();
}

Vec3 ConvexShape::support(const Vec3& d, int& hint) const noexcept {
  Vec3 p = support_core(d, hint);
  if (inflation_ > 0.0) {
    const Scalar n = d.norm();
    if (n > 0.0) p += (inflation_ / n) * d;
  }
  return p;
}

std::vector<Vec3> ConvexShape::core_points(int ring) const {
  std::vector<Vec3> pts;
  ring = std::max(ring, 3);
  switch (core_) {
    case CoreKind::Point:
      pts.push_back(Vec3::Zero());
      break;
    case CoreKind::Segment:
      pts.emplace_back(0, 0, -p_.z());
      pts.emplace_back(0, 0, p_.z());
      break;
    case CoreKind::Box:
      for (int i = 0; i < 8; ++i) {
        pts.emplace_back((i & 1) ? p_.x() : -p_.x(), (i & 2) ? p_.y() : -p_.y(),
                         (i & 4) ? p_.z() : -p_.z());
      }
      break;
    case CoreKind::Cylinder:
    case CoreKind::Frustum: {
      const Scalar rb = p_.x();
      const Scalar rt = core_ == CoreKind::Cylinder ? p_.x() : p_.y();
      for (int i = 0; i < ring; ++i) {
        const Scalar a = 2.0 * kPi * i / ring;
        pts.emplace_back(rb * std::cos(a), rb * std::sin(a), -p_.z());
        if (rt > 0.0) pts.emplace_back(rt * std::cos(a), rt * std::sin(a), p_.z());
      }
      if (rt <= 0.0) pts.emplace_back(0, 0, p_.z());
      break;
    }
    case CoreKind::Hull:
      if (hull_) pts = hull_->vertices;
      break;
  }
  return pts;
}

}  // namespace vigil::geometry
