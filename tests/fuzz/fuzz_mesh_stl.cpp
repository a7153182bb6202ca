// Fuzz target: the STL mesh reader, then the convex hull of what it accepts (the
// limits are checked before qhull, so every accepted input must hull in bounded time).
#include <cmath>
#include <cstdint>

#include "fuzz_support.hpp"
#include "vigil/core/limits.hpp"
#include "vigil/geometry/shape.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace vigil;
  const std::string bytes = fuzz::text(data, size);
  auto v = geometry::parse_mesh_vertices(bytes, "fuzz.stl", ".stl", Vec3::Constant(1e-3));
  if (!v) return 0;
  if (v->empty() || v->size() > kMaxMeshVertices)
    fuzz::property_failed("vertex count within (0, kMaxMeshVertices]");
  for (const Vec3& p : *v) {
    if (!p.allFinite() || p.cwiseAbs().maxCoeff() > kMaxCoordinateM)
      fuzz::property_failed("vertices bounded");
  }
  auto h = geometry::ConvexShape::hull(*v, 0.0);
  if (h && h->hull_data() != nullptr && h->hull_data()->vertices.size() > kMaxHullVertices) {
    fuzz::property_failed("hull within kMaxHullVertices");
  }
  return 0;
}
