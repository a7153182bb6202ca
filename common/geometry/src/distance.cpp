// GJK distance (Eigen, fixed simplex storage, bounded) and EPA penetration depth.
#include "vigil/geometry/distance.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "vigil/core/limits.hpp"

namespace vigil::geometry {

const char* to_string(DistanceStatus s) noexcept {
  switch (s) {
    case DistanceStatus::NotRun:
      return "NotRun";
    case DistanceStatus::Separated:
      return "Separated";
    case DistanceStatus::Touching:
      return "Touching";
    case DistanceStatus::BeyondThreshold:
      return "BeyondThreshold";
    case DistanceStatus::Overlap:
      return "Overlap";
    case DistanceStatus::PenetrationFailed:
      return "PenetrationFailed";
    case DistanceStatus::IterationLimit:
      return "IterationLimit";
    case DistanceStatus::InvalidInput:
      return "InvalidInput";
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

// Expanding polytope (EPA) on the cores' Minkowski difference D = A - B, in A's frame, grown
// from GJK's final simplex (coal's scheme: blow the simplex up to a tetrahedron, then expand
// the face closest to the origin by the support point along its normal). Every polytope
// vertex is a support point, so the polytope lies inside D: the closest face's plane distance
// is a LOWER bound of D's depth, and the support value along that face's normal an UPPER bound
// (moving B by it along the normal makes the cores touch). Both bounds are reported.
constexpr std::size_t kEpaFaces = 2 * kMaxEpaVertices;
constexpr std::size_t kEpaEdges = 3 * kEpaFaces;

struct EpaFace {
  std::array<std::uint16_t, 3> v{};
  Vec3 n = Vec3::UnitX();  // outward unit normal
  Scalar d = 0.0;          // plane distance from the origin (>= 0 while the origin is inside)
  bool alive = false;
};

enum class EpaStatus : std::uint8_t { Converged, Flat, Degenerate, Capacity, IterationLimit };

struct EpaResult {
  EpaStatus status = EpaStatus::Degenerate;
  Scalar upper = 0.0;  // support value along `normal`: moving B by it along normal separates
  Scalar lower = 0.0;  // proven lower bound of the core depth
  Vec3 normal = Vec3::UnitX();
  Vec3 pa = Vec3::Zero(), pb = Vec3::Zero();  // core witnesses, A frame
  int iterations = 0;
};

class Epa {
 public:
  Epa(const ConvexShape& a, const ConvexShape& b, const Mat3& R, const Vec3& t, int& ha, int& hb,
      Scalar tolerance, Scalar rel_tolerance, Scalar scale) noexcept
      : a_(a),
        b_(b),
        R_(R),
        Rt_(R.transpose()),
        t_(t),
        ha_(ha),
        hb_(hb),
        tol_(tolerance),
        rel_(rel_tolerance),
        scale_(scale) {}

  void run(const Simplex& gjk, int max_iterations, EpaResult& out) noexcept;

 private:
  SV support(const Vec3& d) noexcept {
    const Vec3 sa = a_.support_core(d, ha_);
    const Vec3 sb = R_ * b_.support_core(-(Rt_ * d), hb_) + t_;
    return SV{sa - sb, sa, sb};
  }
  bool blow_up(Simplex& s, EpaResult& out) noexcept;
  bool make_face(std::uint16_t i, std::uint16_t j, std::uint16_t k, std::size_t slot) noexcept;
  bool add_face(std::uint16_t i, std::uint16_t j, std::uint16_t k) noexcept;
  void witness(const EpaFace& f, EpaResult& out) const noexcept;
  void toggle_edge(std::uint16_t x, std::uint16_t y) noexcept;
  bool tetrahedron(const Simplex& s) noexcept;
  std::size_t closest_face() const noexcept;
  bool grow(std::size_t closest, const SV& w) noexcept;
  void expand(int max_iterations, EpaResult& out) noexcept;

  const ConvexShape& a_;
  const ConvexShape& b_;
  const Mat3& R_;
  const Mat3 Rt_;
  const Vec3& t_;
  int& ha_;
  int& hb_;
  Scalar tol_, rel_, scale_;
  std::array<SV, kMaxEpaVertices> vert_;
  std::size_t nv_ = 0;
  std::array<EpaFace, kEpaFaces> face_;
  std::size_t nf_ = 0;  // slots in use (alive or dead)
  std::array<std::uint16_t, kEpaFaces> free_{};
  std::size_t nfree_ = 0;
  std::array<std::array<std::uint16_t, 2>, kEpaEdges> edge_{};
  std::size_t ne_ = 0;
  bool edges_overflow_ = false;
};

bool Epa::make_face(std::uint16_t i, std::uint16_t j, std::uint16_t k, std::size_t slot) noexcept {
  const Vec3& p = vert_[i].w;
  Vec3 n = (vert_[j].w - p).cross(vert_[k].w - p);
  const Scalar len = n.norm();
  // A sliver face has no trustworthy normal: the polytope cannot be grown further.
  if (!(len > 1e-13 * scale_ * scale_) || !std::isfinite(len)) return false;
  n /= len;
  EpaFace& f = face_[slot];
  f.v = {i, j, k};
  f.n = n;
  f.d = n.dot(p);
  f.alive = true;
  return true;
}

bool Epa::add_face(std::uint16_t i, std::uint16_t j, std::uint16_t k) noexcept {
  std::size_t slot = 0;
  if (nfree_ > 0) {
    slot = free_[--nfree_];
  } else if (nf_ < kEpaFaces) {
    slot = nf_++;
  } else {
    return false;
  }
  if (make_face(i, j, k, slot)) return true;
  face_[slot].alive = false;
  free_[nfree_++] = static_cast<std::uint16_t>(slot);
  return false;
}

void Epa::toggle_edge(std::uint16_t x, std::uint16_t y) noexcept {
  // The horizon is every edge of the removed faces that only one removed face has.
  for (std::size_t e = 0; e < ne_; ++e) {
    if (edge_[e][0] == y && edge_[e][1] == x) {
      edge_[e] = edge_[--ne_];
      return;
    }
  }
  if (ne_ >= kEpaEdges) {
    edges_overflow_ = true;
    return;
  }
  edge_[ne_++] = {x, y};
}

void Epa::witness(const EpaFace& f, EpaResult& out) const noexcept {
  // Barycentric coordinates of the origin's projection onto the face.
  const SV& A = vert_[f.v[0]];
  const SV& B = vert_[f.v[1]];
  const SV& C = vert_[f.v[2]];
  const Vec3 p = f.d * f.n;
  const Scalar area = (B.w - A.w).cross(C.w - A.w).dot(f.n);
  Scalar la = (B.w - p).cross(C.w - p).dot(f.n) / area;
  Scalar lb = (C.w - p).cross(A.w - p).dot(f.n) / area;
  Scalar lc = 1.0 - la - lb;
  la = std::max(la, Scalar(0));
  lb = std::max(lb, Scalar(0));
  lc = std::max(lc, Scalar(0));
  const Scalar sum = la + lb + lc;
  if (!(sum > 0.0) || !std::isfinite(sum)) {
    out.pa = A.a;
    out.pb = A.b;
    return;
  }
  out.pa = (la * A.a + lb * B.a + lc * C.a) / sum;
  out.pb = (la * A.b + lb * B.b + lc * C.b) / sum;
}

// Grows GJK's simplex (which holds the origin, within tolerance) to a tetrahedron. False when D
// is flat (a point, segment or polygon to within the tolerance): then `out` is final, with the
// flat set's normal and its (tiny) support value as the depth.
bool Epa::blow_up(Simplex& s, EpaResult& out) noexcept {
  const Scalar eps = tol_;
  // The support point among six directions farthest (by `offset`) from the simplex.
  const auto farthest = [&](auto direction, auto offset, Scalar& best) {
    best = 0.0;
    SV best_v = s.v[0];
    for (int k = 0; k < 6; ++k) {
      const SV w = support(direction(k));
      const Scalar off = offset(w.w - s.v[0].w);
      if (off > best) {
        best = off;
        best_v = w;
      }
    }
    return best_v;
  };
  // D is flat here: its normal and support value along it are the answer.
  const auto flat = [&](const Vec3& normal, Scalar upper) {
    out.status = EpaStatus::Flat;
    out.normal = normal;
    out.upper = std::max(Scalar(0), upper);
    out.pa = s.v[0].a;
    out.pb = s.v[0].b;
    return false;
  };
  if (s.n == 1) {
    Scalar best = 0.0;
    const SV best_v = farthest(
        [](int axis) {
          Vec3 d = Vec3::Zero();
          d[axis / 2] = axis % 2 == 0 ? 1.0 : -1.0;
          return d;
        },
        [](const Vec3& r) { return r.norm(); }, best);
    if (!(best > eps)) return flat(Vec3::UnitX(), 0.0);
    s.v[1] = best_v;
    s.n = 2;
  }
  if (s.n == 2) {
    const Vec3 u = (s.v[1].w - s.v[0].w).normalized();
    const Vec3 helper = std::abs(u.x()) < 0.6 ? Vec3::UnitX() : Vec3::UnitY();
    const Vec3 e1 = u.cross(helper).normalized();
    const Vec3 e2 = u.cross(e1);
    Scalar best = 0.0;
    const SV best_v = farthest(
        [&](int k) {
          const Scalar ang = kPi * k / 3.0;
          return Vec3(std::cos(ang) * e1 + std::sin(ang) * e2);
        },
        [&](const Vec3& r) { return Vec3(r - r.dot(u) * u).norm(); }, best);
    if (!(best > eps)) return flat(e1, e1.dot(support(e1).w));
    s.v[2] = best_v;
    s.n = 3;
  }
  if (s.n == 3) {
    Vec3 n = (s.v[1].w - s.v[0].w).cross(s.v[2].w - s.v[0].w);
    const Scalar len = n.norm();
    if (!(len > 1e-13 * scale_ * scale_)) {
      // Collinear (GJK's degenerate triangle): retry from its longest edge.
      int far = 1;
      if ((s.v[2].w - s.v[0].w).squaredNorm() > (s.v[1].w - s.v[0].w).squaredNorm()) far = 2;
      s.v[1] = s.v[static_cast<std::size_t>(far)];
      s.n = 2;
      return blow_up(s, out);
    }
    n /= len;
    const SV up = support(n), down = support(-n);
    const Scalar off_up = n.dot(up.w - s.v[0].w), off_down = -n.dot(down.w - s.v[0].w);
    if (!(std::max(off_up, off_down) > eps)) {
      const Scalar h_up = n.dot(up.w), h_down = -n.dot(down.w);
      return flat(h_up <= h_down ? n : Vec3(-n), std::min(h_up, h_down));
    }
    s.v[3] = off_up >= off_down ? up : down;
    s.n = 4;
  }
  return true;
}

// The simplex `s` (a tetrahedron) without its vertex farthest from the origin: the face that
// keeps the origin.
Simplex drop_farthest(const Simplex& s) noexcept {
  int drop = 0;
  for (int q = 1; q < 4; ++q) {
    if (s.v[static_cast<std::size_t>(q)].w.squaredNorm() >
        s.v[static_cast<std::size_t>(drop)].w.squaredNorm()) {
      drop = q;
    }
  }
  Simplex t3;
  for (int q = 0, m = 0; q < 4; ++q) {
    if (q != drop) t3.v[static_cast<std::size_t>(m++)] = s.v[static_cast<std::size_t>(q)];
  }
  t3.n = 3;
  return t3;
}

bool Epa::tetrahedron(const Simplex& s) noexcept {
  nv_ = 4;
  for (std::size_t i = 0; i < 4; ++i) vert_[i] = s.v[i];
  // Faces wound outwards (the opposite vertex behind each face).
  static constexpr std::uint16_t kTet[4][4] = {
      {0, 1, 2, 3}, {0, 3, 1, 2}, {0, 2, 3, 1}, {1, 3, 2, 0}};
  for (const auto& f : kTet) {
    std::uint16_t i = f[0], j = f[1], k = f[2];
    const Vec3 n = (vert_[j].w - vert_[i].w).cross(vert_[k].w - vert_[i].w);
    if (n.dot(vert_[f[3]].w - vert_[i].w) > 0.0) std::swap(j, k);
    if (!add_face(i, j, k)) return false;
  }
  return true;
}

std::size_t Epa::closest_face() const noexcept {
  std::size_t closest = kEpaFaces;
  for (std::size_t f = 0; f < nf_; ++f) {
    if (face_[f].alive && (closest == kEpaFaces || face_[f].d < face_[closest].d)) closest = f;
  }
  return closest;
}

bool Epa::grow(std::size_t closest, const SV& w) noexcept {
  const auto wi = static_cast<std::uint16_t>(nv_);
  vert_[nv_++] = w;
  ne_ = 0;
  edges_overflow_ = false;
  for (std::size_t f = 0; f < nf_; ++f) {
    EpaFace& g = face_[f];
    if (!g.alive) continue;
    // Faces whose plane holds w count as visible: curved cores (cone generators, cylinder
    // walls) give support points collinear with a horizon edge, a sliver face otherwise.
    if (f != closest && g.n.dot(w.w - vert_[g.v[0]].w) <= -1e-10 * scale_) continue;
    g.alive = false;
    free_[nfree_++] = static_cast<std::uint16_t>(f);
    toggle_edge(g.v[0], g.v[1]);
    toggle_edge(g.v[1], g.v[2]);
    toggle_edge(g.v[2], g.v[0]);
  }
  if (edges_overflow_ || ne_ < 3) return false;
  for (std::size_t e = 0; e < ne_; ++e) {
    if (!add_face(edge_[e][0], edge_[e][1], wi)) return false;
  }
  return true;
}

void Epa::expand(int max_iterations, EpaResult& out) noexcept {
  const int iterations = std::min(max_iterations, static_cast<int>(kMaxEpaVertices) - 4);
  Scalar best_upper = std::numeric_limits<Scalar>::infinity();
  for (int it = 0;; ++it) {
    out.iterations = it;
    const std::size_t closest = closest_face();
    if (closest == kEpaFaces) {
      out.status = EpaStatus::Degenerate;
      return;
    }
    const EpaFace& cf = face_[closest];
    out.lower = std::max(Scalar(0), cf.d);
    const SV w = support(cf.n);
    const Scalar h = cf.n.dot(w.w);
    if (h < best_upper) {
      // Best certificate so far: moving B by h along this normal makes the cores touch.
      best_upper = h;
      out.upper = std::max(h, Scalar(0));
      out.normal = cf.n;
      witness(cf, out);
    }
    if (best_upper - cf.d <= std::max(tol_, rel_ * best_upper)) {
      out.status = EpaStatus::Converged;
      return;
    }
    if (it >= iterations) {
      out.status = EpaStatus::IterationLimit;
      return;
    }
    if (nv_ >= kMaxEpaVertices) {
      out.status = EpaStatus::Capacity;
      return;
    }
    if (!grow(closest, w)) {
      out.status = EpaStatus::Degenerate;
      return;
    }
  }
}

void Epa::run(const Simplex& gjk, int max_iterations, EpaResult& out) noexcept {
  out = EpaResult{};
  Simplex s = gjk;
  if (s.n < 4 && !blow_up(s, out)) return;
  if (!tetrahedron(s)) {
    // Flat tetrahedron: expand from its face nearest the origin instead.
    nf_ = nfree_ = 0;
    if (s.n == 4 && gjk.n == 4) {
      run(drop_farthest(s), max_iterations, out);
      return;
    }
    out.status = EpaStatus::Degenerate;
    return;
  }
  expand(max_iterations, out);
}

bool finite_pose(const Iso3& T) { return T.matrix().allFinite(); }

// One query's setting: B's pose in A's frame and the tolerances.
struct Frame {
  Mat3 Ra, R, Rt;
  Vec3 t;
  Scalar inflation = 0.0, scale = 0.0, abs_tol = 0.0, touch_tol = 0.0;
  bool use_threshold = false;  // early exit on the core distance lower bound
  Scalar thr2 = 0.0;
};

Frame make_frame(const ConvexShape& A, const Iso3& T_world_a, const ConvexShape& B,
                 const Iso3& T_world_b, const DistanceRequest& req) noexcept {
  Frame f;
  // B in A's frame.
  f.Ra = T_world_a.linear();
  f.R = f.Ra.transpose() * T_world_b.linear();
  f.t = f.Ra.transpose() * (T_world_b.translation() - T_world_a.translation());
  f.Rt = f.R.transpose();
  f.inflation = A.inflation() + B.inflation();
  f.scale = std::max({A.size_scale(), B.size_scale(), Scalar(1e-3)});
  f.abs_tol = std::max(req.abs_tolerance, Scalar(1e-15) * (f.scale + f.t.norm()));
  f.touch_tol = 10.0 * f.abs_tol;
  const Scalar core_threshold = req.threshold + f.inflation;
  f.use_threshold = std::isfinite(core_threshold);
  f.thr2 = f.use_threshold ? core_threshold * core_threshold : 0.0;
  return f;
}

// GJK's state: the simplex, its point v closest to the origin, the support hints.
struct Gjk {
  Simplex s;
  Vec3 v;
  int ha = 0, hb = 0;
  Scalar lower = 0.0;  // best core distance lower bound
  bool overlap = false, converged = false, beyond = false;
  int it = 0;
};

void gjk_start(const ConvexShape& A, const ConvexShape& B, const Frame& f, const GjkCache* cache,
               Gjk& g) noexcept {
  if (cache != nullptr && cache->valid && cache->v.allFinite() && cache->v.squaredNorm() > 0.0) {
    g.v = cache->v;
    g.ha = cache->hint_a;
    g.hb = cache->hint_b;
  } else {
    g.v = A.interior_point() - (f.R * B.interior_point() + f.t);
    if (!(g.v.squaredNorm() > 0.0)) g.v = Vec3::UnitX();
  }
}

// The checks before the support point w joins the simplex: true when GJK stops there.
bool gjk_done(const Frame& f, const DistanceRequest& req, const Vec3& w, Scalar vv,
              Gjk& g) noexcept {
  const Scalar vw = g.v.dot(w);
  if (vw > 0.0) g.lower = std::max(g.lower, vw / std::sqrt(vv));
  if (f.use_threshold && vw > 0.0 && vw * vw > f.thr2 * vv) {
    // Separating plane proves distance > threshold.
    g.beyond = true;
    return true;
  }
  if (g.s.n == 0) return false;
  const Scalar gap = vv - vw;  // |v| * (upper - lower)
  if (gap <= std::max(req.rel_tolerance * vv, f.abs_tol * std::sqrt(vv))) {
    g.converged = true;
    return true;
  }
  bool duplicate = false;
  for (int i = 0; i < g.s.n; ++i) {
    if ((g.s.v[static_cast<std::size_t>(i)].w - w).squaredNorm() <= f.abs_tol * f.abs_tol) {
      duplicate = true;
    }
  }
  if (duplicate) g.converged = true;
  return duplicate;
}

// Adds the support point to the simplex and moves v to the simplex's point closest to the
// origin: true when GJK stops there.
bool gjk_advance(const Frame& f, const SV& w, Scalar vv, Gjk& g) noexcept {
  const Simplex prev = g.s;
  g.s.v[static_cast<std::size_t>(g.s.n)] = w;
  ++g.s.n;
  Vec3 nv;
  bool inside = false;
  switch (g.s.n) {
    case 1:
      nv = w.w;
      g.s.l[0] = 1.0;
      break;
    case 2:
      nv = project_segment(g.s);
      break;
    case 3:
      nv = project_triangle(g.s);
      break;
    default:
      nv = project_tetra(g.s, inside);
      break;
  }
  if (inside) {
    g.overlap = true;
    g.v = Vec3::Zero();
    return true;
  }
  const Scalar nvv = nv.squaredNorm();
  if (prev.n > 0 && nvv >= vv) {
    // No progress (rounding): the previous simplex is the answer.
    g.s = prev;
    g.converged = true;
    return true;
  }
  g.v = nv;
  if (nvv <= f.touch_tol * f.touch_tol) {
    g.overlap = true;  // cores touch or overlap
    return true;
  }
  return false;
}

void gjk_run(const ConvexShape& A, const ConvexShape& B, const Frame& f, const DistanceRequest& req,
             Gjk& g) noexcept {
  for (; g.it < req.max_iterations; ++g.it) {
    const Vec3 sa = A.support_core(-g.v, g.ha);
    const Vec3 sb = f.R * B.support_core(f.Rt * g.v, g.hb) + f.t;
    const SV w{sa - sb, sa, sb};
    const Scalar vv = g.v.squaredNorm();
    if (gjk_done(f, req, w.w, vv, g) || gjk_advance(f, w, vv, g)) break;
  }
}

// Witness points of GJK's simplex (A frame).
void gjk_witnesses(const ConvexShape& A, const ConvexShape& B, const Frame& f, Gjk& g, Vec3& pa,
                   Vec3& pb) noexcept {
  pa = Vec3::Zero();
  pb = Vec3::Zero();
  if (g.s.n == 0) {
    pa = A.support_core(-g.v, g.ha);
    pb = f.R * B.support_core(f.Rt * g.v, g.hb) + f.t;
  }
  for (int i = 0; i < g.s.n; ++i) {
    pa += g.s.l[static_cast<std::size_t>(i)] * g.s.v[static_cast<std::size_t>(i)].a;
    pb += g.s.l[static_cast<std::size_t>(i)] * g.s.v[static_cast<std::size_t>(i)].b;
  }
}

void keep_cache(const Gjk& g, GjkCache* cache) noexcept {
  if (cache == nullptr) return;
  cache->hint_a = g.ha;
  cache->hint_b = g.hb;
  if (!g.overlap && g.v.allFinite() && g.v.squaredNorm() > 0.0) {
    cache->v = g.v;
    cache->valid = true;
  }
}

// The answer of one query: the shapes, their frame and GJK's end, witnesses in A's frame.
struct Outcome {
  const ConvexShape& A;
  const Iso3& T_world_a;
  const ConvexShape& B;
  const Frame& f;
  Gjk& g;
  Vec3 pa, pb;

  void finish(const Vec3& a_local, const Vec3& b_local, const Vec3& n_local,
              DistanceResult& res) const noexcept {
    res.point_a = T_world_a * a_local;
    res.point_b = T_world_a * b_local;
    res.normal = f.Ra * n_local;
  }
  // Witnesses along GJK's last direction, of the inflated shapes.
  void finish_along_v(DistanceResult& res) const noexcept {
    const Scalar vn = g.v.norm();
    const Vec3 n = vn > 0.0 ? Vec3(-g.v / vn) : Vec3::UnitX();
    finish(pa + A.inflation() * n, pb - B.inflation() * n, n, res);
  }
  void separated(DistanceResult& res) const noexcept;
  void overlap(const DistanceRequest& req, DistanceResult& res) const noexcept;
};

void Outcome::separated(DistanceResult& res) const noexcept {
  const Scalar core = std::sqrt(g.v.squaredNorm());
  const Vec3 n = -g.v / core;  // from A towards B
  res.distance = core - f.inflation;
  finish(pa + A.inflation() * n, pb - B.inflation() * n, n, res);
  if (res.distance > f.touch_tol) {
    res.status = DistanceStatus::Separated;
  } else if (res.distance >= -f.touch_tol) {
    res.status = DistanceStatus::Touching;
    res.distance = 0.0;
  } else {
    // Round cores closer than their inflation: depth = inflation - core distance. Report it
    // from the core distance's LOWER bound along the final normal (the separating plane of
    // one more support call), so moving B by the depth along normal always separates.
    res.status = DistanceStatus::Overlap;
    int ha2 = g.ha, hb2 = g.hb;
    const Vec3 w = A.support_core(-g.v, ha2) - (f.R * B.support_core(f.Rt * g.v, hb2) + f.t);
    const Scalar lower_core = std::clamp(g.v.dot(w) / core, Scalar(0), core);
    res.distance = lower_core - f.inflation;
    res.depth_gap = core - lower_core;
  }
}

void Outcome::overlap(const DistanceRequest& req, DistanceResult& res) const noexcept {
  if (!req.penetration) {
    res.status = f.inflation > 0.0 ? DistanceStatus::Overlap : DistanceStatus::Touching;
    res.distance = f.inflation > 0.0 ? -f.inflation : 0.0;
    if (f.inflation == 0.0 && g.s.n == 4) {
      res.status = DistanceStatus::Overlap;
    }
    finish(pa, pb, Vec3::UnitX(), res);
    return;
  }
  const Scalar pen_tol = std::max(req.penetration_tolerance, f.touch_tol);
  Epa epa(A, B, f.R, f.t, g.ha, g.hb, pen_tol, req.rel_tolerance, f.scale);
  EpaResult e;
  epa.run(g.s, req.max_penetration_iterations, e);
  res.iterations += e.iterations;
  const Vec3 n = e.normal;
  const Scalar depth = e.upper + f.inflation;
  res.depth_gap = std::max(Scalar(0), e.upper - e.lower);
  if (e.status == EpaStatus::Converged || e.status == EpaStatus::Flat) {
    finish(e.pa + A.inflation() * n, e.pb - B.inflation() * n, n, res);
    if (depth <= f.touch_tol && f.inflation <= f.touch_tol) {
      res.status = DistanceStatus::Touching;
      res.distance = 0.0;
      return;
    }
    res.status = DistanceStatus::Overlap;
    res.distance = -depth;
    return;
  }
  // No certified depth. The best normal's support value is still an upper bound of the depth
  // (moving B by it separates), so the distance stays conservative; the scene fails safe.
  res.status = DistanceStatus::PenetrationFailed;
  res.distance = -std::max(depth, f.inflation);
  finish(e.pa + A.inflation() * n, e.pb - B.inflation() * n, n, res);
}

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
  const Frame f = make_frame(A, T_world_a, B, T_world_b, req);
  Gjk g;
  gjk_start(A, B, f, cache, g);
  gjk_run(A, B, f, req, g);
  res.iterations = g.it + 1;
  Outcome out{A, T_world_a, B, f, g, Vec3::Zero(), Vec3::Zero()};
  gjk_witnesses(A, B, f, g, out.pa, out.pb);
  keep_cache(g, cache);
  if (g.beyond) {
    res.status = DistanceStatus::BeyondThreshold;
    res.distance = std::max(g.lower - f.inflation, req.threshold);
    out.finish_along_v(res);
  } else if (!g.overlap && !g.converged) {
    // Iteration limit: report the lower bound; the scene counts it as a collision.
    res.status = DistanceStatus::IterationLimit;
    res.distance = g.lower - f.inflation;
    out.finish_along_v(res);
  } else if (!g.overlap) {
    out.separated(res);
  } else {
    out.overlap(req, res);  // cores touch or overlap
  }
}

Scalar depth_upper_bound(const ConvexShape& a, const Iso3& T_world_a, const ConvexShape& b,
                         const Iso3& T_world_b, const Vec3& n_world) noexcept {
  // Support of A along n and of B against n, both inflated: their gap along n is how far B
  // must move along n until a separating plane normal to n exists.
  int ha = 0, hb = 0;
  const Scalar reach_a =
      n_world.dot(T_world_a * a.support(T_world_a.linear().transpose() * n_world, ha));
  const Scalar back_b =
      n_world.dot(T_world_b * b.support(-(T_world_b.linear().transpose() * n_world), hb));
  const Scalar bound = reach_a - back_b;
  return std::isfinite(bound) ? std::max(bound, Scalar(0))
                              : std::numeric_limits<Scalar>::infinity();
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
