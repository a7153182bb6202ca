#include "vigil/planner/scan_pattern.hpp"

#include <cmath>
#include <functional>
#include <optional>
#include <sstream>

namespace vigil::planner {
namespace {

using PoseAt = std::function<Iso3(Scalar s)>;  // s in [0, 1] along one segment

/// Pose with the view direction `view` (unit) and reference x direction `ref`.
Iso3 view_pose(const Vec3& position, const Vec3& view, const Vec3& ref, Scalar roll) {
  const Vec3 z = view.normalized();
  Vec3 x = (ref - ref.dot(z) * z).normalized();
  x = Eigen::AngleAxis<Scalar>(roll, z) * x;
  const Vec3 y = z.cross(x);
  Iso3 T = Iso3::Identity();
  T.linear().col(0) = x;
  T.linear().col(1) = y;
  T.linear().col(2) = z;
  T.translation() = position;
  return T;
}

Error<ScanError> bad(const std::string& what) { return {ScanError::InvalidParameter, what}; }

}  // namespace

const char* to_string(PatternKind k) noexcept {
  switch (k) {
    case PatternKind::Grid:
      return "grid";
    case PatternKind::Cylindrical:
      return "cylindrical";
    case PatternKind::Spherical:
      return "spherical";
  }
  return "?";
}

bool parse_pattern(const std::string& s, PatternKind& out) noexcept {
  for (PatternKind k : {PatternKind::Grid, PatternKind::Cylindrical, PatternKind::Spherical}) {
    if (s == to_string(k)) {
      out = k;
      return true;
    }
  }
  return false;
}

const char* to_string(ScanError e) noexcept {
  switch (e) {
    case ScanError::InvalidParameter:
      return "InvalidParameter";
    case ScanError::TooManySteps:
      return "TooManySteps";
  }
  return "?";
}

namespace {

/// Why `p` cannot be scanned, or nothing.
std::optional<Error<ScanError>> check_params(const ScanParams& p) {
  if (!(p.speed_m_s > 0.0) || !std::isfinite(p.speed_m_s)) return bad("speed must be > 0 m/s");
  if (!(p.dt_s > 0.0) || !std::isfinite(p.dt_s)) return bad("dt must be > 0 s");
  if (p.passes < 1 || p.passes > 1000) return bad("passes must be in [1, 1000]");
  if (!(p.standoff_m >= 0.0)) return bad("standoff must be >= 0 m");
  if (!(p.part_height_m > 0.0)) return bad("part height must be > 0 m");
  if (p.kind != PatternKind::Grid && !(p.part_radius_m > 0.0)) {
    return bad("part radius must be > 0 m");
  }
  if (p.kind == PatternKind::Grid && (!(p.grid_size_x_m > 0.0) || !(p.grid_size_y_m >= 0.0))) {
    return bad("grid size must be > 0 m");
  }
  if (p.kind == PatternKind::Spherical &&
      !(p.elevation_min_rad >= -kPi / 2 && p.elevation_max_rad <= kPi / 2 &&
        p.elevation_min_rad <= p.elevation_max_rad)) {
    return bad("spherical elevations must satisfy -90 <= min <= max <= 90 deg");
  }
  return std::nullopt;
}

/// The scan's poses, one every speed * dt along each segment, at most max_steps.
struct Segments {
  ScanPath& out;
  Scalar spacing = 0.0;
  std::size_t max_steps = 0;
  bool too_many = false;

  /// Appends a segment of the given length; the first pose is skipped when it repeats the
  /// previous segment's last one.
  void append(const PoseAt& at, Scalar length, int pass, bool first) {
    const auto n =
        static_cast<std::size_t>(std::max<Scalar>(1.0, std::ceil(length / spacing - 1e-9)));
    for (std::size_t i = first ? 0 : 1; i <= n; ++i) {
      if (out.T_part_tool.size() >= max_steps) {
        too_many = true;
        return;
      }
      out.T_part_tool.push_back(at(static_cast<Scalar>(i) / static_cast<Scalar>(n)));
      out.pass.push_back(pass);
    }
  }
};

/// Rings around the part's axis, alternating in direction, joined by straight climbs.
void cylindrical_scan(const ScanParams& p, Segments& seg) {
  const Vec3 up = Vec3::UnitZ();
  const Scalar r = p.part_radius_m + p.standoff_m;
  const bool explicit_z = p.ring_z_low_m >= 0.0 && p.ring_z_high_m >= 0.0;
  auto height = [&](int k) {
    if (explicit_z) {
      if (p.passes == 1) return 0.5 * (p.ring_z_low_m + p.ring_z_high_m);
      return p.ring_z_low_m + (p.ring_z_high_m - p.ring_z_low_m) * static_cast<Scalar>(k) /
                                  static_cast<Scalar>(p.passes - 1);
    }
    return p.part_height_m * (static_cast<Scalar>(k) + 0.5) / static_cast<Scalar>(p.passes);
  };
  auto ring_pose = [&](Scalar phi, Scalar z) {
    const Vec3 radial(std::cos(phi), std::sin(phi), 0.0);
    return view_pose(Vec3(r * radial.x(), r * radial.y(), z), -radial, up, p.tool_roll_rad);
  };
  for (int k = 0; k < p.passes; ++k) {
    const bool forward = (k % 2) == 0;
    const Scalar z = height(k);
    seg.append([&](Scalar s) { return ring_pose(2.0 * kPi * (forward ? s : 1.0 - s), z); },
               2.0 * kPi * r, k, k == 0);
    if (k + 1 < p.passes) {
      const Scalar z1 = height(k + 1);
      // The ring ends where it began (phi = 0 mod 2 pi): climb straight up.
      seg.append([&](Scalar s) { return ring_pose(0.0, z + s * (z1 - z)); }, std::abs(z1 - z), -1,
                 false);
    }
  }
}

/// Circles of latitude on a sphere about the part's centre, joined along a meridian.
void spherical_scan(const ScanParams& p, Segments& seg) {
  const Scalar r = p.part_radius_m + p.standoff_m;
  const Vec3 centre(0.0, 0.0, 0.5 * p.part_height_m);
  auto elevation = [&](int k) {
    if (p.passes == 1) return 0.5 * (p.elevation_min_rad + p.elevation_max_rad);
    return p.elevation_min_rad + (p.elevation_max_rad - p.elevation_min_rad) *
                                     static_cast<Scalar>(k) / static_cast<Scalar>(p.passes - 1);
  };
  auto sphere_pose = [&](Scalar phi, Scalar el) {
    const Vec3 dir(std::cos(el) * std::cos(phi), std::cos(el) * std::sin(phi), std::sin(el));
    const Vec3 meridian(-std::sin(el) * std::cos(phi), -std::sin(el) * std::sin(phi), std::cos(el));
    return view_pose(centre + r * dir, -dir, meridian, p.tool_roll_rad);
  };
  for (int k = 0; k < p.passes; ++k) {
    const bool forward = (k % 2) == 0;
    const Scalar el = elevation(k);
    seg.append([&](Scalar s) { return sphere_pose(2.0 * kPi * (forward ? s : 1.0 - s), el); },
               2.0 * kPi * r * std::cos(el), k, k == 0);
    if (k + 1 < p.passes) {
      const Scalar el1 = elevation(k + 1);
      seg.append([&](Scalar s) { return sphere_pose(0.0, el + s * (el1 - el)); },
                 r * std::abs(el1 - el), -1, false);
    }
  }
}

/// Rows over the part's top, back and forth (a raster).
void grid_scan(const ScanParams& p, Segments& seg) {
  const Vec3 up = Vec3::UnitZ();
  const Scalar z = p.part_height_m + p.standoff_m;
  auto row_y = [&](int k) {
    if (p.passes == 1) return 0.0;
    return -0.5 * p.grid_size_y_m +
           p.grid_size_y_m * static_cast<Scalar>(k) / static_cast<Scalar>(p.passes - 1);
  };
  auto grid_pose = [&](Scalar x, Scalar y) {
    return view_pose(Vec3(x, y, z), -up, Vec3::UnitX(), p.tool_roll_rad);
  };
  const Scalar hx = 0.5 * p.grid_size_x_m;
  for (int k = 0; k < p.passes; ++k) {
    const bool forward = (k % 2) == 0;
    const Scalar y = row_y(k);
    seg.append([&](Scalar s) { return grid_pose(forward ? -hx + 2 * hx * s : hx - 2 * hx * s, y); },
               p.grid_size_x_m, k, k == 0);
    if (k + 1 < p.passes) {
      const Scalar y1 = row_y(k + 1);
      const Scalar x_end = forward ? hx : -hx;
      seg.append([&](Scalar s) { return grid_pose(x_end, y + s * (y1 - y)); }, std::abs(y1 - y), -1,
                 false);
    }
  }
}

}  // namespace

Result<ScanPath, Error<ScanError>> make_scan(const ScanParams& p, std::size_t max_steps) {
  if (auto err = check_params(p)) return *err;
  ScanPath out;
  out.dt_s = p.dt_s;
  Segments seg{out, p.speed_m_s * p.dt_s, max_steps};
  switch (p.kind) {
    case PatternKind::Cylindrical:
      cylindrical_scan(p, seg);
      break;
    case PatternKind::Spherical:
      spherical_scan(p, seg);
      break;
    case PatternKind::Grid:
      grid_scan(p, seg);
      break;
  }
  if (seg.too_many) {
    std::ostringstream os;
    os << "scan needs more than " << max_steps
       << " time steps: raise dt or speed, or lower the passes";
    return Error<ScanError>{ScanError::TooManySteps, os.str()};
  }
  return out;
}

}  // namespace vigil::planner
