// Convex hulls through qhull's reentrant API, with vertex adjacency for hill climbing.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <utility>

extern "C" {
#include <libqhull_r/qhull_ra.h>
}

#include "vigil/core/limits.hpp"
#include "vigil/geometry/shape.hpp"

namespace vigil::geometry {

namespace {

struct MemStream {
  char* buf = nullptr;
  std::size_t len = 0;
  FILE* f = nullptr;
  MemStream() { f = open_memstream(&buf, &len); }
  ~MemStream() {
    if (f) std::fclose(f);
    std::free(buf);
  }
  std::string text() {
    if (f) std::fflush(f);
    std::string s = buf ? std::string(buf, len) : std::string();
    while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
    const auto nl = s.find('\n');
    return nl == std::string::npos ? s : s.substr(0, nl);
  }
};

// Hull input for qhull: 4 to kMaxMeshVertices finite points within kMaxCoordinateM, as x,y,z.
// Bounded before qhull runs: its time and memory grow with the points it is given.
Result<std::vector<coordT>, GeometryResultError> hull_coordinates(std::span<const Vec3> points) {
  if (points.size() < 4) {
    return GeometryResultError{
        GeometryError::HullFailed,
        "convex hull needs at least 4 points, got " + std::to_string(points.size())};
  }
  if (points.size() > kMaxMeshVertices) {
    return GeometryResultError{
        GeometryError::TooManyVertices,
        std::to_string(points.size()) +
            " hull points, above kMaxMeshVertices = " + std::to_string(kMaxMeshVertices)};
  }
  std::vector<coordT> coords;
  coords.reserve(points.size() * 3);
  for (const Vec3& p : points) {
    if (!p.allFinite()) {
      return GeometryResultError{GeometryError::InvalidShape, "non-finite hull point"};
    }
    if (!(p.cwiseAbs().maxCoeff() <= kMaxCoordinateM)) {
      return GeometryResultError{
          GeometryError::InvalidShape,
          "hull point coordinate " + std::to_string(p.cwiseAbs().maxCoeff()) +
              " m above kMaxCoordinateM = " + std::to_string(kMaxCoordinateM) + " m"};
    }
    coords.push_back(p.x());
    coords.push_back(p.y());
    coords.push_back(p.z());
  }
  return coords;
}

using Edges = std::vector<std::pair<std::uint32_t, std::uint32_t>>;

// Copies qhull's vertices into `data`; returns each qhull vertex id's index there.
std::vector<int> copy_vertices(qhT* qh, HullData& data) {
  std::vector<int> index(static_cast<std::size_t>(qh->vertex_id) + 1, -1);
  vertexT* vertex;
  FORALLvertices {
    index[vertex->id] = static_cast<int>(data.vertices.size());
    data.vertices.emplace_back(vertex->point[0], vertex->point[1], vertex->point[2]);
  }
  return index;
}

// Counts qhull's facets into `data`, keeps the triangles wound along the outward normal, and
// returns every pair of vertices that share a facet, both ways.
Edges copy_facets(qhT* qh, const std::vector<int>& index, HullData& data) {
  Edges edges;
  facetT* facet;
  FORALLfacets {
    int ids[64];
    int k = 0;
    vertexT* vertex;
    vertexT** vertexp;
    FOREACHvertex_(facet->vertices) {
      if (k < 64) ids[k++] = index[vertex->id];
    }
    ++data.face_count;
    if (k == 3) {
      std::array<std::uint32_t, 3> tri{static_cast<std::uint32_t>(ids[0]),
                                       static_cast<std::uint32_t>(ids[1]),
                                       static_cast<std::uint32_t>(ids[2])};
      const Vec3& p0 = data.vertices[tri[0]];
      const Vec3 n = (data.vertices[tri[1]] - p0).cross(data.vertices[tri[2]] - p0);
      const Vec3 fn(facet->normal[0], facet->normal[1], facet->normal[2]);
      if (n.dot(fn) < 0) std::swap(tri[1], tri[2]);
      data.triangles.push_back(tri);
    }
    for (int i = 0; i < k; ++i) {
      for (int j = i + 1; j < k; ++j) {
        auto a = static_cast<std::uint32_t>(ids[i]);
        auto b = static_cast<std::uint32_t>(ids[j]);
        edges.emplace_back(a, b);
        edges.emplace_back(b, a);
      }
    }
  }
  return edges;
}

// Vertex adjacency for hill climbing, in compressed rows: neighbours of vertex i are
// neighbours[neighbour_offset[i] .. neighbour_offset[i + 1]).
void build_neighbours(Edges edges, HullData& data) {
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  const std::size_t n = data.vertices.size();
  data.neighbour_offset.assign(n + 1, 0);
  for (const auto& e : edges) ++data.neighbour_offset[e.first + 1];
  for (std::size_t i = 0; i < n; ++i) data.neighbour_offset[i + 1] += data.neighbour_offset[i];
  data.neighbours.resize(edges.size());
  for (std::size_t i = 0; i < edges.size(); ++i) data.neighbours[i] = edges[i].second;
}

// The hull of a successful qhull run: vertices, faces, interior point, volume, adjacency.
void copy_hull(qhT* qh, HullData& data) {
  const std::vector<int> index = copy_vertices(qh, data);
  Edges edges = copy_facets(qh, index, data);
  for (const Vec3& x : data.vertices) data.interior += x;
  if (!data.vertices.empty()) data.interior /= static_cast<Scalar>(data.vertices.size());
  qh_getarea(qh, qh->facet_list);
  data.volume = qh->totvol;
  build_neighbours(std::move(edges), data);
}

}  // namespace

Result<ConvexShape, GeometryResultError> ConvexShape::hull(std::span<const Vec3> points,
                                                           Scalar margin) {
  auto coords = hull_coordinates(points);
  if (!coords) return coords.error();
  MemStream err;
  qhT qh_storage;
  qhT* qh = &qh_storage;
  qh_zero(qh, err.f);
  // TAn: qhull stops once the hull has more vertices than kMaxHullVertices allows, so its
  // work is bounded by the limit, not by the input (all 100 000 points on a sphere would
  // otherwise be hulled in full before the count check below refuses them).
  char options[64];
  std::snprintf(options, sizeof options, "qhull Qt TA%zu", kMaxHullVertices - 2);
  const int exitcode = qh_new_qhull(qh, 3, static_cast<int>(points.size()), coords->data(), False,
                                    options, nullptr, err.f);
  auto data = std::make_shared<HullData>();
  std::string failure;
  if (exitcode != 0) {
    failure = "qhull failed (exit " + std::to_string(exitcode) + "): " + err.text();
  } else {
    copy_hull(qh, *data);
  }
  qh_freeqhull(qh, !qh_ALL);
  int curlong = 0, totlong = 0;
  qh_memfreeshort(qh, &curlong, &totlong);
  if (!failure.empty()) return GeometryResultError{GeometryError::HullFailed, failure};
  if (data->vertices.size() > kMaxHullVertices) {
    return GeometryResultError{
        GeometryError::TooManyVertices,
        "the hull has more than kMaxHullVertices = " + std::to_string(kMaxHullVertices) +
            " vertices (qhull stopped there)"};
  }
  // Hulls stay in the caller's frame; the tolerance scale follows the coordinates' magnitude.
  Scalar scale = 0.0;
  for (const Vec3& v : data->vertices) scale = std::max(scale, v.cwiseAbs().maxCoeff());
  ConvexShape s = make(ShapeKind::Hull, CoreKind::Hull, Vec3::Zero(), margin, margin);
  s.scale_ = scale + margin;
  if (!(s.scale_ > 0.0)) s.scale_ = 1e-3;
  s.hull_ = std::move(data);
  return s;
}

Result<ConvexShape, GeometryResultError> ConvexShape::from_mesh_file(
    const std::filesystem::path& file, const Vec3& scale, Scalar margin) {
  auto pts = load_mesh_vertices(file, scale);
  if (!pts) return pts.error();
  auto h = hull(*pts, margin);
  if (!h) {
    return GeometryResultError{h.error().code, file.string() + ": " + h.error().message};
  }
  return h;
}

}  // namespace vigil::geometry
