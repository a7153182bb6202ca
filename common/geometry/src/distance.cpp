// GJK distance (Eigen, fixed simplex storage, bounded) and libccd MPR penetration depth.
#include "vigil/geometry/distance.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include <ccd/ccd.h>

namespace vigil::geometry {

const char* to_string(DistanceStatus s) noexcept {
  switch (s) {
    case DistanceStatus::NotRun: return "NotRun";
    case DistanceStatus::Separated: return "Separated";
    case DistanceStatus::Touching: return "Touching";
    case DistanceStatus::BeyondThreshold: return "BeyondThreshold";
    case DistanceStatus::Overlap: return "Overlap";
    case DistanceStatus::PenetrationFailed: return "PenetrationFailed";
    case DistanceStatus::IterationLimit: return "IterationLimit";
    case DistanceStatus::InvalidInput: return "InvalidInput";
  }
  return "unknown";
}

namespace {

// Simplex vertex: w = a - b, all in A's frame.
struct SV {
  Vec3 w, a, b;
};

struct Simplex {
  std::array<SV, 4> v;
  std::array<Scalar, 4> l{};
  int n = 0;
};

Vec3 keep1(Simplex& s, int i) {
  if (i != 0) s.v[0] = s.v[static_cast<std::size_t>(i)];
  s.n = 1;
  s.l[0] = 1.0;
  return s.v[0].w;
}

Vec3 keep2(Simplex& s, int i, int j, Scalar u) {
  const SV vi = s.v[static_cast<std::size_t>(i)];
  const SV vj = s.v[static_cast<std::size_t>(j)];
  s.v[0] = vi;
  s.v[1] = vj;
  s.n = 2;
  u = std::clamp(u, Scalar(0), Scalar(1));
  s.l[0] = 1.0 - u;
  s.l[1] = u;
  return vi.w + u * (vj.w - vi.w);
}

Vec3 project_segment(Simplex& s) {
  const Vec3 A = s.v[0].w;
  const Vec3 ab = s.v[1].w - A;
  const Scalar d = ab.squaredNorm();
  const Scalar t = -A.dot(ab);
  if (t <= 0.0 || d <= 0.0) return keep1(s, 0);
  if (t >= d) return keep1(s, 1);
  return keep2(s, 0, 1, t / d);
}

// Closest point of a triangle to the origin (Ericson, Real-Time Collision Detection 5.1.5).
Vec3 project_triangle(Simplex& s) {
  const Vec3 a = s.v[0].w, b = s.v[1].w, c = s.v[2].w;
  const Vec3 ab = b - a, ac = c - a;
  const Scalar d1 = -ab.dot(a), d2 = -ac.dot(a);
  if (d1 <= 0.0 && d2 <= 0.0) return keep1(s, 0);
  const Scalar d3 = -ab.dot(b), d4 = -ac.dot(b);
  if (d3 >= 0.0 && d4 <= d3) return keep1(s, 1);
  const Scalar vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) {
    const Scalar den = d1 - d3;
    return keep2(s, 0, 1, den > 0.0 ? d1 / den : 0.0);
  }
  const Scalar d5 = -ab.dot(c), d6 = -ac.dot(c);
  if (d6 >= 0.0 && d5 <= d6) return keep1(s, 2);
  const Scalar vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) {
    const Scalar den = d2 - d6;
    return keep2(s, 0, 2, den > 0.0 ? d2 / den : 0.0);
  }
  const Scalar va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) {
    const Scalar den = (d4 - d3) + (d5 - d6);
    return keep2(s, 1, 2, den > 0.0 ? (d4 - d3) / den : 0.0);
  }
  const Scalar sum = va + vb + vc;
  if (!(sum > 0.0) || !std::isfinite(sum)) {
    // Degenerate (collinear) triangle: best of its edges.
    Simplex best;
    Scalar best_d = std::numeric_limits<Scalar>::infinity();
    Vec3 best_v = a;
    const int e[3][2] = {{0, 1}, {0, 2}, {1, 2}};
    for (const auto& ij : e) {
      Simplex t;
      t.v[0] = s.v[static_cast<std::size_t>(ij[0])];
      t.v[1] = s.v[static_cast<std::size_t>(ij[1])];
      t.n = 2;
      const Vec3 p = project_segment(t);
      if (p.squaredNorm() < best_d) {
        best_d = p.squaredNorm();
        best = t;
        best_v = p;
      }
    }
    s = best;
    return best_v;
  }
  const Scalar v = vb / sum, w = vc / sum;
  s.n = 3;
  s.l[0] = 1.0 - v - w;
  s.l[1] = v;
  s.l[2] = w;
  return a + v * ab + w * ac;
}

// Closest point of a tetrahedron; `inside` when the origin is enclosed.
Vec3 project_tetra(Simplex& s, bool& inside) {
  static constexpr int kFaces[4][4] = {{0, 1, 2, 3}, {0, 1, 3, 2}, {0, 2, 3, 1}, {1, 2, 3, 0}};
  Simplex best;
  Scalar best_d = std::numeric_limits<Scalar>::infinity();
  Vec3 best_v = Vec3::Zero();
  bool any = false;
  for (const auto& f : kFaces) {
    const Vec3& wi = s.v[static_cast<std::size_t>(f[0])].w;
    const Vec3& wj = s.v[static_cast<std::size_t>(f[1])].w;
    const Vec3& wk = s.v[static_cast<std::size_t>(f[2])].w;
    const Vec3& wl = s.v[static_cast<std::size_t>(f[3])].w;
    const Vec3 n = (wj - wi).cross(wk - wi);
    const Scalar so = -n.dot(wi);
    const Scalar sl = n.dot(wl - wi);
    const bool outside = (so * sl < 0.0) || sl == 0.0;
    if (!outside) continue;
    any = true;
    Simplex t;
    t.v[0] = s.v[static_cast<std::size_t>(f[0])];
    t.v[1] = s.v[static_cast<std::size_t>(f[1])];
    t.v[2] = s.v[static_cast<std::size_t>(f[2])];
    t.n = 3;
    const Vec3 p = project_triangle(t);
    if (p.squaredNorm() < best_d) {
      best_d = p.squaredNorm();
      best = t;
      best_v = p;
    }
  }
  if (!any) {
    inside = true;
    return Vec3::Zero();
  }
  inside = false;
  s = best;
  return best_v;
}

// libccd glue, in A's frame (large world offsets cancel in the relative pose).
struct CcdObject {
  const ConvexShape* shape;
  Mat3 R;
  Vec3 t;
  mutable int hint;
  mutable int budget;  // support calls left; then a fixed point, which ends MPR's loops
  mutable Vec3 last;
};

void ccd_support(const void* obj, const ccd_vec3_t* dir, ccd_vec3_t* out) {
  const auto* o = static_cast<const CcdObject*>(obj);
  if (o->budget > 0) {
    --o->budget;
    const Vec3 d(dir->v[0], dir->v[1], dir->v[2]);
    o->last = o->R * o->shape->support(o->R.transpose() * d, o->hint) + o->t;
  } else {
    o->budget = -1;
  }
  out->v[0] = o->last.x();
  out->v[1] = o->last.y();
  out->v[2] = o->last.z();
}

void ccd_center(const void* obj, ccd_vec3_t* out) {
  const auto* o = static_cast<const CcdObject*>(obj);
  const Vec3 c = o->R * o->shape->interior_point() + o->t;
  out->v[0] = c.x();
  out->v[1] = c.y();
  out->v[2] = c.z();
}

struct Penetration {
  int rc = -1;  // 0 intersecting, -1 not, -3 budget exhausted
  Scalar depth = 0.0;
  Vec3 dir = Vec3::UnitX(), pos = Vec3::Zero();
};

Penetration mpr_penetration(const ConvexShape& a, const ConvexShape& b, const Mat3& R,
                            const Vec3& t, int max_iterations, int hint_a, int hint_b) {
  CcdObject oa{&a, Mat3::Identity(), Vec3::Zero(), hint_a, 4 * max_iterations + 32, Vec3::Zero()};
  CcdObject ob{&b, R, t, hint_b, 4 * max_iterations + 32, t};
  ccd_t ccd;
  CCD_INIT(&ccd);
  ccd.support1 = ccd_support;
  ccd.support2 = ccd_support;
  ccd.center1 = ccd_center;
  ccd.center2 = ccd_center;
  ccd.max_iterations = static_cast<unsigned long>(max_iterations);
  ccd.mpr_tolerance = 1e-9 * std::max(a.size_scale(), b.size_scale());
  ccd_real_t depth = 0;
  ccd_vec3_t dir, pos;
  Penetration p;
  p.rc = ccdMPRPenetration(&oa, &ob, &ccd, &depth, &dir, &pos);
  if (oa.budget < 0 || ob.budget < 0) {
    p.rc = -3;
    return p;
  }
  if (p.rc == 0) {
    p.depth = depth;
    p.dir = Vec3(dir.v[0], dir.v[1], dir.v[2]);
    p.pos = Vec3(pos.v[0], pos.v[1], pos.v[2]);
    if (!std::isfinite(p.depth) || !p.dir.allFinite() || !p.pos.allFinite()) p.rc = -3;
  }
  return p;
}

bool finite_pose(const Iso3& T) { return T.matrix().allFinite(); }

}  // namespace

void distance(const ConvexShape& A, const Iso3& T_world_a, const ConvexShape& B,
              const Iso3& T_world_b, const DistanceRequest& req, DistanceResult& res,
              GjkCache* cache) noexcept {
  res = DistanceResult{};
  if (!A.valid() || !B.valid() || !finite_pose(T_world_a) || !finite_pose(T_world_b)) {
    res.status = DistanceStatus::InvalidInput;
    res.distance = 0.0;
    return;
  }
  // B in A's frame.
  const Mat3 Ra = T_world_a.linear();
  const Mat3 R = Ra.transpose() * T_world_b.linear();
  const Vec3 t = Ra.transpose() * (T_world_b.translation() - T_world_a.translation());
  const Mat3 Rt = R.transpose();
  const Scalar inflation = A.inflation() + B.inflation();
  const Scalar scale = std::max({A.size_scale(), B.size_scale(), Scalar(1e-3)});
  const Scalar abs_tol = std::max(req.abs_tolerance, Scalar(1e-15) * (scale + t.norm()));
  const Scalar touch_tol = 10.0 * abs_tol;
  // Early exit on the core distance lower bound.
  const Scalar core_threshold = req.threshold + inflation;
  const bool use_threshold = std::isfinite(core_threshold);
  const Scalar thr2 = use_threshold ? core_threshold * core_threshold : 0.0;

  int ha = 0, hb = 0;
  Vec3 v;
  if (cache != nullptr && cache->valid && cache->v.allFinite() && cache->v.squaredNorm() > 0.0) {
    v = cache->v;
    ha = cache->hint_a;
    hb = cache->hint_b;
  } else {
    v = A.interior_point() - (R * B.interior_point() + t);
    if (!(v.squaredNorm() > 0.0)) v = Vec3::UnitX();
  }

  Simplex s;
  Scalar lower = 0.0;  // best core distance lower bound
  bool overlap = false, converged = false;
  int it = 0;
  for (; it < req.max_iterations; ++it) {
    const Vec3 sa = A.support_core(-v, ha);
    const Vec3 sb = R * B.support_core(Rt * v, hb) + t;
    const Vec3 w = sa - sb;
    const Scalar vv = v.squaredNorm();
    const Scalar vw = v.dot(w);
    if (vw > 0.0) lower = std::max(lower, vw / std::sqrt(vv));
    if (use_threshold && vw > 0.0 && vw * vw > thr2 * vv) {
      // Separating plane proves distance > threshold.
      res.status = DistanceStatus::BeyondThreshold;
      break;
    }
    if (s.n > 0) {
      const Scalar gap = vv - vw;  // |v| * (upper - lower)
      if (gap <= std::max(req.rel_tolerance * vv, abs_tol * std::sqrt(vv))) {
        converged = true;
        break;
      }
      bool duplicate = false;
      for (int i = 0; i < s.n; ++i) {
        if ((s.v[static_cast<std::size_t>(i)].w - w).squaredNorm() <= abs_tol * abs_tol) {
          duplicate = true;
        }
      }
      if (duplicate) {
        converged = true;
        break;
      }
    }
    const Simplex prev = s;
    s.v[static_cast<std::size_t>(s.n)] = SV{w, sa, sb};
    ++s.n;
    Vec3 nv;
    bool inside = false;
    switch (s.n) {
      case 1: nv = w; s.l[0] = 1.0; break;
      case 2: nv = project_segment(s); break;
      case 3: nv = project_triangle(s); break;
      default: nv = project_tetra(s, inside); break;
    }
    if (inside) {
      overlap = true;
      v = Vec3::Zero();
      break;
    }
    const Scalar nvv = nv.squaredNorm();
    if (prev.n > 0 && nvv >= vv) {
      // No progress (rounding): the previous simplex is the answer.
      s = prev;
      converged = true;
      break;
    }
    v = nv;
    if (nvv <= touch_tol * touch_tol) {
      overlap = true;  // cores touch or overlap
      break;
    }
  }

  res.iterations = it + 1;
  // Witness points of the current simplex (A frame).
  Vec3 pa = Vec3::Zero(), pb = Vec3::Zero();
  if (s.n == 0) {
    pa = A.support_core(-v, ha);
    pb = R * B.support_core(Rt * v, hb) + t;
  }
  for (int i = 0; i < s.n; ++i) {
    pa += s.l[static_cast<std::size_t>(i)] * s.v[static_cast<std::size_t>(i)].a;
    pb += s.l[static_cast<std::size_t>(i)] * s.v[static_cast<std::size_t>(i)].b;
  }
  if (cache != nullptr) {
    cache->hint_a = ha;
    cache->hint_b = hb;
    if (!overlap && v.allFinite() && v.squaredNorm() > 0.0) {
      cache->v = v;
      cache->valid = true;
    }
  }

  const auto finish = [&](const Vec3& a_local, const Vec3& b_local, const Vec3& n_local) {
    res.point_a = T_world_a * a_local;
    res.point_b = T_world_a * b_local;
    res.normal = Ra * n_local;
  };

  if (res.status == DistanceStatus::BeyondThreshold) {
    res.distance = std::max(lower - inflation, req.threshold);
    const Scalar vn = v.norm();
    const Vec3 n = vn > 0.0 ? Vec3(-v / vn) : Vec3::UnitX();
    finish(pa + A.inflation() * n, pb - B.inflation() * n, n);
    return;
  }
  if (!overlap && !converged) {
    // Iteration limit: report the lower bound; the scene counts it as a collision.
    res.status = DistanceStatus::IterationLimit;
    res.distance = lower - inflation;
    const Scalar vn = v.norm();
    const Vec3 n = vn > 0.0 ? Vec3(-v / vn) : Vec3::UnitX();
    finish(pa + A.inflation() * n, pb - B.inflation() * n, n);
    return;
  }
  if (!overlap) {
    const Scalar core = std::sqrt(v.squaredNorm());
    const Vec3 n = -v / core;  // from A towards B
    res.distance = core - inflation;
    finish(pa + A.inflation() * n, pb - B.inflation() * n, n);
    if (res.distance > touch_tol) {
      res.status = DistanceStatus::Separated;
    } else if (res.distance >= -touch_tol) {
      res.status = DistanceStatus::Touching;
      res.distance = 0.0;
    } else {
      res.status = DistanceStatus::Overlap;  // round cores: exact depth
    }
    return;
  }
  // Cores touch or overlap.
  if (!req.penetration) {
    res.status = inflation > 0.0 ? DistanceStatus::Overlap : DistanceStatus::Touching;
    res.distance = inflation > 0.0 ? -inflation : 0.0;
    if (inflation == 0.0 && s.n == 4) {
      res.status = DistanceStatus::Overlap;
    }
    finish(pa, pb, Vec3::UnitX());
    return;
  }
  const Penetration p = mpr_penetration(A, B, R, t, req.max_penetration_iterations, ha, hb);
  if (p.rc == 0) {
    if (p.depth <= touch_tol && inflation <= touch_tol) {
      res.status = DistanceStatus::Touching;
      res.distance = 0.0;
      const Vec3 n = p.dir.squaredNorm() > 0.5 ? p.dir.normalized() : Vec3::UnitX();
      finish(p.pos, p.pos, n);
      return;
    }
    res.status = DistanceStatus::Overlap;
    res.distance = -p.depth;
    const Vec3 n = p.dir.squaredNorm() > 0.5 ? p.dir.normalized() : Vec3::UnitX();
    // Moving B by depth along n separates them: A's deepest point is ahead along n.
    finish(p.pos + 0.5 * p.depth * n, p.pos - 0.5 * p.depth * n, n);
    return;
  }
  if (p.rc == -1 && inflation <= touch_tol && s.n < 4) {
    // MPR sees no intersection and GJK only reached the boundary: touching.
    res.status = DistanceStatus::Touching;
    res.distance = 0.0;
    finish(pa, pb, Vec3::UnitX());
    return;
  }
  res.status = DistanceStatus::PenetrationFailed;
  res.distance = -inflation;
  finish(pa, pb, Vec3::UnitX());
}

bool closer_than(const ConvexShape& a, const Iso3& T_world_a, const ConvexShape& b,
                 const Iso3& T_world_b, Scalar threshold, GjkCache* cache) noexcept {
  DistanceRequest req;
  req.threshold = threshold;
  req.penetration = false;
  DistanceResult r;
  distance(a, T_world_a, b, T_world_b, req, r, cache);
  if (counts_as_collision(r.status)) return true;
  if (r.status == DistanceStatus::BeyondThreshold) return false;
  return r.distance < threshold;
}

}  // namespace vigil::geometry
