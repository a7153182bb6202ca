// Signed distance between two convex shapes: own GJK (separated), own EPA (overlapping).
#pragma once

#include <cstdint>
#include <limits>

#include "vigil/core/types.hpp"
#include "vigil/geometry/shape.hpp"

namespace vigil::geometry {

/// What a distance query found. Every status except Separated, Touching and
/// BeyondThreshold counts as a collision for the scene (fail safe).
enum class DistanceStatus : std::uint8_t {
  NotRun,             ///< not computed (e.g. culled by bounding volumes); distance is a bound
  Separated,          ///< exact distance > 0 within tolerance, witness points valid
  Touching,           ///< |distance| below tolerance; distance 0
  BeyondThreshold,    ///< early exit: proven farther than the threshold; distance = lower bound
  Overlap,            ///< penetration; distance = -depth (EPA, certified to depth_gap)
  PenetrationFailed,  ///< overlap proven, depth not certified; distance = -(an upper bound)
  IterationLimit,     ///< GJK did not converge in max_iterations; distance = lower bound
  InvalidInput,       ///< non-finite pose or invalid shape
};
const char* to_string(DistanceStatus s) noexcept;

/// True when the scene must treat this result as a collision.
[[nodiscard]] constexpr bool counts_as_collision(DistanceStatus s) noexcept {
  return s == DistanceStatus::Overlap || s == DistanceStatus::PenetrationFailed ||
         s == DistanceStatus::IterationLimit || s == DistanceStatus::InvalidInput;
}

struct DistanceRequest {
  /// Stop as soon as the distance is proven larger than this (m); +inf for the exact value.
  Scalar threshold = std::numeric_limits<Scalar>::infinity();
  /// Relative tolerance of the GJK gap (upper - lower bound) to the distance.
  Scalar rel_tolerance = 1e-6;
  /// Absolute tolerance floor, m (relevant near contact).
  Scalar abs_tolerance = 1e-9;
  int max_iterations = 128;
  /// Compute the penetration depth when overlapping (EPA). When false, an overlap is
  /// reported as Overlap with distance -inflation or 0 (collision known, depth not computed).
  bool penetration = true;
  /// EPA stops when the depth's upper and lower bounds are this close (m), or within
  /// rel_tolerance of the depth. At most kMaxEpaVertices - 4 iterations.
  Scalar penetration_tolerance = 1e-9;
  int max_penetration_iterations = 128;
};

struct DistanceResult {
  DistanceStatus status = DistanceStatus::NotRun;
  Scalar distance = 0.0;        ///< signed, m (negative = penetration depth)
  Vec3 point_a = Vec3::Zero();  ///< witness on A, world frame
  Vec3 point_b = Vec3::Zero();  ///< witness on B, world frame
  Vec3 normal = Vec3::UnitX();  ///< unit, from A towards B (separation direction of B)
  int iterations = 0;           ///< GJK (+ EPA) iterations used
  /// Overlap: certified gap between the reported depth (an upper bound: moving B by it along
  /// normal separates the pair) and the proven lower bound of the depth; m.
  Scalar depth_gap = 0.0;
};

/// Warm start of one pair, kept across queries (coal habit): last separating direction in A's
/// frame and the hull vertices last used as supports.
struct GjkCache {
  Vec3 v = Vec3::Zero();
  int hint_a = 0, hint_b = 0;
  bool valid = false;
  void reset() noexcept { *this = GjkCache{}; }
};

/// Signed distance between A at T_world_a and B at T_world_b. noexcept, no heap, bounded.
/// `cache` may be null (cold start).
void distance(const ConvexShape& a, const Iso3& T_world_a, const ConvexShape& b,
              const Iso3& T_world_b, const DistanceRequest& request, DistanceResult& result,
              GjkCache* cache = nullptr) noexcept;

/// Upper bound of the penetration depth of A and B (m), from their support functions along
/// one direction: moving B by it along `n_world` (unit, world, from A towards B) separates them,
/// so minus the bound is a lower bound of the signed distance (>= 0; two support calls).
[[nodiscard]] Scalar depth_upper_bound(const ConvexShape& a, const Iso3& T_world_a,
                                       const ConvexShape& b, const Iso3& T_world_b,
                                       const Vec3& n_world) noexcept;

/// Boolean query: true when closer than `threshold` (m) or when the query fails (fail safe).
[[nodiscard]] bool closer_than(const ConvexShape& a, const Iso3& T_world_a, const ConvexShape& b,
                               const Iso3& T_world_b, Scalar threshold,
                               GjkCache* cache = nullptr) noexcept;

}  // namespace vigil::geometry
