// Mesh readers: binary and ASCII STL, Wavefront OBJ (vertices; faces are checked, not kept).
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>

#include "vigil/geometry/shape.hpp"

namespace vigil::geometry {

namespace {

using R = Result<std::vector<Vec3>, GeometryResultError>;

GeometryResultError parse_error(const std::filesystem::path& f, const std::string& where,
                                const std::string& what) {
  return {GeometryError::MeshParse, f.string() + ":" + where + ": " + what};
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

R read_binary_stl(const std::filesystem::path& f, const std::string& bytes, const Vec3& scale) {
  std::uint32_t n = 0;
  std::memcpy(&n, bytes.data() + 80, 4);
  std::vector<Vec3> pts;
  pts.reserve(static_cast<std::size_t>(n) * 3);
  for (std::uint32_t t = 0; t < n; ++t) {
    const char* rec = bytes.data() + 84 + static_cast<std::size_t>(t) * 50;
    for (int k = 0; k < 3; ++k) {
      float xyz[3];
      std::memcpy(xyz, rec + 12 + 12 * k, 12);
      const Vec3 p(xyz[0], xyz[1], xyz[2]);
      if (!p.allFinite()) {
        return parse_error(f, "triangle " + std::to_string(t + 1),
                           "non-finite vertex " + std::to_string(k + 1));
      }
      pts.push_back(p.cwiseProduct(scale));
    }
  }
  return pts;
}

R read_ascii_stl(const std::filesystem::path& f, const std::string& text, const Vec3& scale) {
  std::istringstream in(text);
  std::string line;
  std::vector<Vec3> pts;
  int line_no = 0;
  int in_loop = -1;  // vertices seen in the current loop, -1 outside
  bool seen_solid = false;
  while (std::getline(in, line)) {
    ++line_no;
    std::istringstream ls(line);
    std::string word;
    if (!(ls >> word)) continue;
    word = lower(word);
    const std::string where = "line " + std::to_string(line_no);
    if (word == "solid") {
      seen_solid = true;
    } else if (word == "vertex") {
      if (in_loop < 0) return parse_error(f, where, "'vertex' outside 'outer loop'");
      double x, y, z;
      if (!(ls >> x >> y >> z)) return parse_error(f, where, "expected 'vertex x y z'");
      const Vec3 p(x, y, z);
      if (!p.allFinite()) return parse_error(f, where, "non-finite vertex");
      pts.push_back(p.cwiseProduct(scale));
      ++in_loop;
    } else if (word == "outer") {
      in_loop = 0;
    } else if (word == "endloop") {
      if (in_loop != 3) {
        return parse_error(f, where,
                           "facet loop has " + std::to_string(std::max(in_loop, 0)) +
                               " vertices, expected 3");
      }
      in_loop = -1;
    } else if (word == "facet" || word == "endfacet" || word == "endsolid") {
      // nothing to check
    } else {
      return parse_error(f, where, "unexpected keyword '" + word + "'");
    }
  }
  if (!seen_solid) return parse_error(f, "line 1", "missing 'solid'");
  if (in_loop >= 0) return parse_error(f, "line " + std::to_string(line_no), "unterminated loop");
  return pts;
}

R read_obj(const std::filesystem::path& f, const std::string& text, const Vec3& scale) {
  std::istringstream in(text);
  std::string line;
  std::vector<Vec3> pts;
  int line_no = 0;
  struct Face {
    long index;
    int line;
  };
  std::vector<Face> refs;
  while (std::getline(in, line)) {
    ++line_no;
    std::istringstream ls(line);
    std::string word;
    if (!(ls >> word) || word[0] == '#') continue;
    const std::string where = "line " + std::to_string(line_no);
    if (word == "v") {
      double x, y, z;
      if (!(ls >> x >> y >> z)) return parse_error(f, where, "expected 'v x y z'");
      const Vec3 p(x, y, z);
      if (!p.allFinite()) return parse_error(f, where, "non-finite vertex");
      pts.push_back(p.cwiseProduct(scale));
    } else if (word == "f") {
      std::string tok;
      int count = 0;
      while (ls >> tok) {
        char* end = nullptr;
        const long idx = std::strtol(tok.c_str(), &end, 10);
        if (end == tok.c_str() || idx == 0) {
          return parse_error(f, where, "bad face index '" + tok + "'");
        }
        refs.push_back({idx < 0 ? static_cast<long>(pts.size()) + idx + 1 : idx, line_no});
        ++count;
      }
      if (count < 3) return parse_error(f, where, "face with fewer than 3 vertices");
    }
    // vn, vt, o, g, s, usemtl, mtllib: not needed for a hull.
  }
  for (const Face& r : refs) {
    if (r.index < 1 || r.index > static_cast<long>(pts.size())) {
      return parse_error(f, "line " + std::to_string(r.line),
                         "face index " + std::to_string(r.index) + " out of range (1.." +
                             std::to_string(pts.size()) + ")");
    }
  }
  return pts;
}

}  // namespace

R load_mesh_vertices(const std::filesystem::path& file, const Vec3& scale) {
  std::ifstream in(file, std::ios::binary);
  if (!in) return GeometryResultError{GeometryError::FileNotFound, file.string() + ": cannot open"};
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string ext = lower(file.extension().string());
  R r = std::vector<Vec3>{};
  if (ext == ".stl") {
    bool binary = false;
    if (bytes.size() >= 84) {
      std::uint32_t n = 0;
      std::memcpy(&n, bytes.data() + 80, 4);
      binary = bytes.size() == 84 + static_cast<std::size_t>(n) * 50;
    }
    // Binary files may start with "solid" too; text has no NUL bytes.
    const bool text = bytes.find('\0') == std::string::npos ||
                      bytes.find('\0') > std::min<std::size_t>(bytes.size(), 512);
    const bool ascii = bytes.compare(0, 5, "solid") == 0 && !binary && text;
    if (binary) {
      r = read_binary_stl(file, bytes, scale);
    } else if (ascii) {
      r = read_ascii_stl(file, bytes, scale);
    } else if (bytes.size() >= 84) {
      std::uint32_t n = 0;
      std::memcpy(&n, bytes.data() + 80, 4);
      return parse_error(file, "header",
                         "binary STL declares " + std::to_string(n) + " triangles (" +
                             std::to_string(84 + static_cast<std::size_t>(n) * 50) +
                             " bytes) but the file has " + std::to_string(bytes.size()) +
                             " bytes");
    } else {
      return parse_error(file, "header", "too short for an STL file");
    }
  } else if (ext == ".obj") {
    r = read_obj(file, bytes, scale);
  } else {
    return GeometryResultError{GeometryError::UnknownFormat,
                               file.string() + ": unknown mesh format '" + ext +
                                   "' (expected .stl or .obj)"};
  }
  if (!r) return r;
  if (r->empty()) return GeometryResultError{GeometryError::MeshEmpty, file.string() + ": no vertices"};
  return r;
}

}  // namespace vigil::geometry
