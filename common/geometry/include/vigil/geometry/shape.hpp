// Convex collision shapes: a core (point, segment, box, cylinder, frustum, hull) plus a margin.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "vigil/core/result.hpp"
#include "vigil/core/types.hpp"

namespace vigil::geometry {

/// What the user asked for. Spheres are a point core and capsules a segment core, each
/// inflated by its radius (coal habit): distances between them are then exact.
enum class ShapeKind : std::uint8_t { Sphere, Box, Cylinder, Capsule, Cone, Hull };
const char* to_string(ShapeKind k) noexcept;

/// The convex set the support function describes before the margin is added.
enum class CoreKind : std::uint8_t { Point, Segment, Box, Cylinder, Frustum, Hull };

enum class GeometryError : std::uint8_t {
  FileNotFound,          ///< mesh file missing or unreadable
  MeshParse,             ///< malformed STL/OBJ (message names file and line or triangle)
  MeshEmpty,             ///< no vertices
  UnknownFormat,         ///< not .stl / .obj
  HullFailed,            ///< qhull failed (flat or degenerate point set)
  TooManyVertices,       ///< hull above kMaxHullVertices
  InvalidShape,          ///< negative or non-finite dimension
  TooManyBodies,         ///< scene above kMaxBodies
  TooManyPairs,          ///< scene above kMaxPairs
  BadLink,               ///< link index out of range
  UnknownPair,           ///< pair not in the scene
  BadThresholds,         ///< pair thresholds non-finite or d_low > d_high
  StartPoseInCollision,  ///< a pair overlaps at the start pose (check_start_pose)
};
const char* to_string(GeometryError e) noexcept;

using GeometryResultError = Error<GeometryError>;

/// Hull data: vertices and their adjacency (CSR) for hill-climbing support search.
struct HullData {
  std::vector<Vec3> vertices;
  std::vector<std::uint32_t> neighbour_offset;  ///< size vertices+1
  std::vector<std::uint32_t> neighbours;
  std::vector<std::array<std::uint32_t, 3>> triangles;  ///< outward (counter-clockwise)
  std::size_t face_count = 0;                           ///< triangles of the (triangulated) hull
  Scalar volume = 0.0;                                  ///< m^3
  Vec3 interior = Vec3::Zero();                         ///< vertex mean: a point strictly inside
};

/// Vertices above this use hill climbing on the adjacency; below, brute force is faster.
inline constexpr std::size_t kHillClimbMinVertices = 32;

/// One convex shape in its own frame. Copies share hull data (immutable after creation).
/// support() and support_core() are noexcept, allocation-free and bounded.
class ConvexShape {
 public:
  ConvexShape() = default;

  /// Sphere of radius r (m), centred at the origin.
  static ConvexShape sphere(Scalar radius, Scalar margin = 0.0);
  /// Box of full extents size (m), centred.
  static ConvexShape box(const Vec3& size, Scalar margin = 0.0);
  /// Cylinder along z, centred, of the given radius and full length (m).
  static ConvexShape cylinder(Scalar radius, Scalar length, Scalar margin = 0.0);
  /// Capsule along z: a segment of full length `length` inflated by radius.
  static ConvexShape capsule(Scalar radius, Scalar length, Scalar margin = 0.0);
  /// Cone or frustum along z, centred: bottom radius at z = -length/2, top at +length/2.
  static ConvexShape cone(Scalar radius_bottom, Scalar radius_top, Scalar length,
                          Scalar margin = 0.0);
  /// Convex hull of points (qhull). Fails on fewer than 4 non-coplanar points.
  static Result<ConvexShape, GeometryResultError> hull(std::span<const Vec3> points,
                                                       Scalar margin = 0.0);
  /// Hull of a mesh file (binary/ASCII STL, OBJ), each vertex scaled component-wise.
  static Result<ConvexShape, GeometryResultError> from_mesh_file(const std::filesystem::path& file,
                                                                 const Vec3& scale = Vec3::Ones(),
                                                                 Scalar margin = 0.0);

  [[nodiscard]] bool valid() const noexcept { return valid_; }
  [[nodiscard]] ShapeKind kind() const noexcept { return kind_; }
  [[nodiscard]] CoreKind core() const noexcept { return core_; }
  /// Inflation radius of the core: shape radius (sphere, capsule) + user margin; m.
  [[nodiscard]] Scalar inflation() const noexcept { return inflation_; }
  /// The user margin alone (protective hull); m.
  [[nodiscard]] Scalar margin() const noexcept { return margin_; }
  /// Core parameters: box half extents; cylinder (r, r, h/2); frustum (r_bottom, r_top, h/2);
  /// segment (0, 0, h/2).
  [[nodiscard]] const Vec3& params() const noexcept { return p_; }
  [[nodiscard]] const HullData* hull_data() const noexcept { return hull_.get(); }
  /// Size scale used for tolerances (largest half extent of the core + inflation); m.
  [[nodiscard]] Scalar size_scale() const noexcept { return scale_; }

  /// Support point of the core in direction d (need not be unit). `hint` is the warm-start
  /// vertex index for hulls (in/out); other cores ignore it.
  [[nodiscard]] Vec3 support_core(const Vec3& d, int& hint) const noexcept;
  /// Support point of the inflated shape (core + inflation along d/|d|).
  [[nodiscard]] Vec3 support(const Vec3& d, int& hint) const noexcept;
  /// A point strictly inside the core (origin for primitives, vertex mean for hulls).
  [[nodiscard]] Vec3 interior_point() const noexcept {
    return hull_ ? hull_->interior : Vec3::Zero();
  }

  /// Points whose convex hull is the core (hull vertices, box corners, ...); for cylinders and
  /// frusta, `ring` points per rim (their polygon is inscribed, so callers needing an enclosing
  /// set must inflate; see bounds.cpp). Used by bounding volumes and by FCL oracles.
  [[nodiscard]] std::vector<Vec3> core_points(int ring = 32) const;

 private:
  static ConvexShape make(ShapeKind k, CoreKind c, const Vec3& p, Scalar inflation, Scalar margin);
  Vec3 hull_support(const Vec3& d, int& hint) const noexcept;

  ShapeKind kind_ = ShapeKind::Sphere;
  CoreKind core_ = CoreKind::Point;
  Vec3 p_ = Vec3::Zero();
  Scalar inflation_ = 0.0;
  Scalar margin_ = 0.0;
  Scalar scale_ = 0.0;
  bool valid_ = false;
  std::shared_ptr<const HullData> hull_;
};

/// Mesh vertices of an STL (binary or ASCII) or OBJ file, scaled. Errors name file and
/// line (ASCII) or triangle (binary).
/// Distinct vertices only (first occurrence order); at most kMaxMeshVertices, each
/// coordinate within kMaxCoordinateM after scaling; the file is at most kMaxMeshFileBytes.
Result<std::vector<Vec3>, GeometryResultError> load_mesh_vertices(const std::filesystem::path& file,
                                                                  const Vec3& scale = Vec3::Ones());
/// The same from the file's bytes; `file` names it in messages, `extension` (".stl", ".obj")
/// picks the format.
Result<std::vector<Vec3>, GeometryResultError> parse_mesh_vertices(
    std::string_view bytes, const std::string& file, const std::string& extension,
    const Vec3& scale = Vec3::Ones());

}  // namespace vigil::geometry
