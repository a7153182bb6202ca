// Mesh readers: binary and ASCII STL, Wavefront OBJ (vertices; faces are checked, not kept).
// Every count and coordinate is bounded (limits.hpp) before the hull is built: a mesh that is
// too large is refused here in milliseconds, not after minutes in qhull.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <numeric>
#include <string>
#include <string_view>

#include "vigil/core/limits.hpp"
#include "vigil/core/parse_number.hpp"
#include "vigil/core/text_file.hpp"
#include "vigil/geometry/shape.hpp"

namespace vigil::geometry {

namespace {

using R = Result<std::vector<Vec3>, GeometryResultError>;

GeometryResultError parse_error(const std::string& f, const std::string& where,
                                const std::string& what) {
  return {GeometryError::MeshParse, f + ":" + where + ": " + what};
}

std::string lower(std::string_view s) {
  std::string out(s);
  std::transform(out.begin(), out.end(), out.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return out;
}

/// Whitespace-separated words of one line.
std::vector<std::string_view> words(std::string_view s) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && std::isspace(static_cast<unsigned char>(s[i]))) ++i;
    std::size_t j = i;
    while (j < s.size() && !std::isspace(static_cast<unsigned char>(s[j]))) ++j;
    if (j > i) out.push_back(s.substr(i, j - i));
    i = j;
  }
  return out;
}

/// Calls f(line_number, line) for every line of text (1-based; '\r' kept as blank).
template <typename F>
bool for_each_line(std::string_view text, F&& f) {
  std::size_t i = 0;
  int line_no = 0;
  while (i < text.size()) {
    std::size_t j = text.find('\n', i);
    if (j == std::string_view::npos) j = text.size();
    if (!f(++line_no, text.substr(i, j - i))) return false;
    i = j + 1;
  }
  return true;
}

/// The scaled vertex, or an error naming where and the limit it breaks.
bool checked_vertex(const std::string& f, const std::string& where, const Vec3& raw,
                    const Vec3& scale, Vec3& out, GeometryResultError& err) {
  if (!raw.allFinite()) {
    err = parse_error(f, where, "non-finite vertex");
    return false;
  }
  out = raw.cwiseProduct(scale);
  if (!(out.cwiseAbs().maxCoeff() <= kMaxCoordinateM)) {
    char b[96];  // %g: "1e+37 m", not 38 digits of std::to_string
    std::snprintf(b, sizeof b,
                  ": vertex coordinate %g m (after scaling) above kMaxCoordinateM = %g m",
                  out.cwiseAbs().maxCoeff(), kMaxCoordinateM);
    err = {GeometryError::InvalidShape, f + ":" + where + b};
    return false;
  }
  return true;
}

GeometryResultError too_many(const std::string& f, const std::string& where, const char* what,
                             std::size_t limit, const char* name) {
  return {GeometryError::TooManyVertices, f + ":" + where + ": more than " + name + " = " +
                                              std::to_string(limit) + " " + what +
                                              " (checked before the hull is built)"};
}

R read_binary_stl(const std::string& f, std::string_view bytes, const Vec3& scale) {
  std::uint32_t n = 0;
  std::memcpy(&n, bytes.data() + 80, 4);
  if (n > kMaxMeshTriangles)
    return too_many(f, "header", "triangles", kMaxMeshTriangles, "kMaxMeshTriangles");
  std::vector<Vec3> pts;
  pts.reserve(static_cast<std::size_t>(n) * 3);
  GeometryResultError err;
  for (std::uint32_t t = 0; t < n; ++t) {
    const char* rec = bytes.data() + 84 + static_cast<std::size_t>(t) * 50;
    for (int k = 0; k < 3; ++k) {
      float xyz[3];
      std::memcpy(xyz, rec + 12 + static_cast<std::ptrdiff_t>(12 * k), 12);
      Vec3 p;
      if (!checked_vertex(f,
                          "triangle " + std::to_string(t + 1) + " vertex " + std::to_string(k + 1),
                          Vec3(xyz[0], xyz[1], xyz[2]), scale, p, err)) {
        return err;
      }
      pts.push_back(p);
    }
  }
  return pts;
}

/// Three strict numbers from words[first..first+2].
bool three(const std::vector<std::string_view>& w, std::size_t first, Vec3& v) {
  if (w.size() < first + 3) return false;
  for (std::size_t k = 0; k < 3; ++k) {
    const auto r = parse_double(w[first + k]);
    if (!r) return false;
    v[static_cast<Eigen::Index>(k)] = *r;
  }
  return true;
}

R read_ascii_stl(const std::string& f, std::string_view text, const Vec3& scale) {
  std::vector<Vec3> pts;
  int in_loop = -1;  // vertices seen in the current loop, -1 outside
  bool seen_solid = false;
  int last_line = 0;
  GeometryResultError err;
  const bool ok = for_each_line(text, [&](int line_no, std::string_view line) {
    last_line = line_no;
    const auto w = words(line);
    if (w.empty()) return true;
    const std::string word = lower(w[0]);
    const std::string where = "line " + std::to_string(line_no);
    if (word == "solid") {
      seen_solid = true;
    } else if (word == "vertex") {
      if (in_loop < 0) return (err = parse_error(f, where, "'vertex' outside 'outer loop'")), false;
      Vec3 raw;
      if (w.size() != 4 || !three(w, 1, raw))
        return (err = parse_error(f, where, "expected 'vertex x y z'")), false;
      if (pts.size() >= 3 * kMaxMeshTriangles) {
        return (err = too_many(f, where, "triangles", kMaxMeshTriangles, "kMaxMeshTriangles")),
               false;
      }
      Vec3 p;
      if (!checked_vertex(f, where, raw, scale, p, err)) return false;
      pts.push_back(p);
      ++in_loop;
    } else if (word == "outer") {
      in_loop = 0;
    } else if (word == "endloop") {
      if (in_loop != 3) {
        err = parse_error(
            f, where,
            "facet loop has " + std::to_string(std::max(in_loop, 0)) + " vertices, expected 3");
        return false;
      }
      in_loop = -1;
    } else if (word == "facet" || word == "endfacet" || word == "endsolid") {
      // nothing to check
    } else {
      return (err = parse_error(f, where,
                                "unexpected keyword '" + std::string(w[0].substr(0, 40)) + "'")),
             false;
    }
    return true;
  });
  if (!ok) return err;
  if (!seen_solid) return parse_error(f, "line 1", "missing 'solid'");
  if (in_loop >= 0) return parse_error(f, "line " + std::to_string(last_line), "unterminated loop");
  return pts;
}

R read_obj(const std::string& f, std::string_view text, const Vec3& scale) {
  std::vector<Vec3> pts;
  struct Face {
    long index;
    int line;
  };
  std::vector<Face> refs;
  GeometryResultError err;
  const bool ok = for_each_line(text, [&](int line_no, std::string_view line) {
    const auto w = words(line);
    if (w.empty() || w[0][0] == '#') return true;
    const std::string where = "line " + std::to_string(line_no);
    if (w[0] == "v") {
      Vec3 raw;
      // "v x y z", "v x y z w" (weight) or "v x y z r g b" (colour): x y z only.
      if (w.size() < 4 || w.size() > 7 || !three(w, 1, raw)) {
        return (err = parse_error(f, where, "expected 'v x y z'")), false;
      }
      if (pts.size() >= kMaxMeshVertices) {
        return (err = too_many(f, where, "vertices", kMaxMeshVertices, "kMaxMeshVertices")), false;
      }
      Vec3 p;
      if (!checked_vertex(f, where, raw, scale, p, err)) return false;
      pts.push_back(p);
    } else if (w[0] == "f") {
      if (w.size() < 4)
        return (err = parse_error(f, where, "face with fewer than 3 vertices")), false;
      for (std::size_t k = 1; k < w.size(); ++k) {
        // "i", "i/t", "i/t/n" or "i//n": the vertex index is the part before the first '/'.
        const std::string_view tok = w[k].substr(0, w[k].find('/'));
        const auto idx = parse_int<long>(tok, -static_cast<long>(kMaxMeshVertices),
                                         static_cast<long>(kMaxMeshVertices));
        if (!idx || *idx == 0) {
          return (err = parse_error(f, where,
                                    "bad face index '" + std::string(w[k].substr(0, 40)) + "'")),
                 false;
        }
        if (refs.size() >= 3 * kMaxMeshTriangles) {
          return (err = too_many(f, where, "face corners", 3 * kMaxMeshTriangles,
                                 "3 * kMaxMeshTriangles")),
                 false;
        }
        refs.push_back({*idx < 0 ? static_cast<long>(pts.size()) + *idx + 1 : *idx, line_no});
      }
    }
    // vn, vt, o, g, s, usemtl, mtllib: not needed for a hull.
    return true;
  });
  if (!ok) return err;
  for (const Face& r : refs) {
    if (r.index < 1 || r.index > static_cast<long>(pts.size())) {
      return parse_error(f, "line " + std::to_string(r.line),
                         "face index " + std::to_string(r.index) + " out of range (1.." +
                             std::to_string(pts.size()) + ")");
    }
  }
  return pts;
}

/// Drops exact duplicates (an STL repeats each vertex for every triangle), keeping the first
/// occurrence in order, then bounds the distinct count before qhull sees it.
Status<GeometryResultError> dedupe(const std::string& f, std::vector<Vec3>& pts) {
  std::vector<std::uint32_t> order(pts.size());
  std::iota(order.begin(), order.end(), 0u);
  const auto less = [&](std::uint32_t a, std::uint32_t b) {
    const Vec3 &p = pts[a], &q = pts[b];
    if (p.x() != q.x()) return p.x() < q.x();
    if (p.y() != q.y()) return p.y() < q.y();
    if (p.z() != q.z()) return p.z() < q.z();
    return a < b;
  };
  std::sort(order.begin(), order.end(), less);
  std::vector<char> keep(pts.size(), 0);
  for (std::size_t i = 0; i < order.size(); ++i) {
    if (i == 0 || pts[order[i]] != pts[order[i - 1]]) keep[order[i]] = 1;
  }
  std::size_t n = 0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (keep[i]) pts[n++] = pts[i];
  }
  pts.resize(n);
  if (n > kMaxMeshVertices) {
    return GeometryResultError{
        GeometryError::TooManyVertices,
        f + ": " + std::to_string(n) + " distinct vertices, above kMaxMeshVertices = " +
            std::to_string(kMaxMeshVertices) + " (checked before the hull is built)"};
  }
  return {};
}

}  // namespace

R parse_mesh_vertices(std::string_view bytes, const std::string& file, const std::string& extension,
                      const Vec3& scale) {
  if (!scale.allFinite() || !(scale.cwiseAbs().minCoeff() > 0.0)) {
    return GeometryResultError{GeometryError::InvalidShape,
                               file + ": mesh scale must be finite and non-zero"};
  }
  const std::string ext = lower(extension);
  R r = std::vector<Vec3>{};
  if (ext == ".stl") {
    bool binary = false;
    std::uint32_t n = 0;
    if (bytes.size() >= 84) {
      std::memcpy(&n, bytes.data() + 80, 4);
      binary = bytes.size() == 84 + static_cast<std::size_t>(n) * 50;
    }
    // Binary files may start with "solid" too; text has no NUL bytes.
    const auto nul = bytes.find('\0');
    const bool text =
        nul == std::string_view::npos || nul > std::min<std::size_t>(bytes.size(), 512);
    const bool ascii = bytes.substr(0, 5) == "solid" && !binary && text;
    if (binary) {
      r = read_binary_stl(file, bytes, scale);
    } else if (ascii) {
      r = read_ascii_stl(file, bytes, scale);
    } else if (bytes.size() >= 84) {
      return parse_error(file, "header",
                         "binary STL declares " + std::to_string(n) + " triangles (" +
                             std::to_string(84 + static_cast<std::size_t>(n) * 50) +
                             " bytes) but the file has " + std::to_string(bytes.size()) + " bytes");
    } else {
      return parse_error(file, "header", "too short for an STL file");
    }
  } else if (ext == ".obj") {
    r = read_obj(file, bytes, scale);
  } else {
    return GeometryResultError{GeometryError::UnknownFormat, file + ": unknown mesh format '" +
                                                                 ext + "' (expected .stl or .obj)"};
  }
  if (!r) return r;
  if (r->empty()) return GeometryResultError{GeometryError::MeshEmpty, file + ": no vertices"};
  if (auto st = dedupe(file, *r); !st) return st.error();
  return r;
}

R load_mesh_vertices(const std::filesystem::path& file, const Vec3& scale) {
  auto bytes = read_text_file(file, kMaxMeshFileBytes);
  if (!bytes)
    return GeometryResultError{GeometryError::FileNotFound, "mesh " + bytes.error().message};
  return parse_mesh_vertices(*bytes, file.string(), file.extension().string(), scale);
}

}  // namespace vigil::geometry
