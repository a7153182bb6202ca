// vigil-cellgen: writes the reference cell's link meshes (binary STL, ~5000 triangles each).
//
// Each mesh is a procedurally tessellated "rounded tube": a straight spine with a superellipse
// cross-section, elliptic end caps and a few shallow ring grooves (the concave detail the
// watchdog's convex hull must bridge). Straight sections keep the convex hull small (hundreds
// of faces) while the mesh itself has ~5000 triangles, like the paper's CAD meshes.
// Coordinates are in the URDF link frames of common/cell/reference/cell.urdf (docs/cell.md).
//
// Usage: vigil-cellgen <output meshes folder>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

namespace {

struct V3 {
  double x = 0, y = 0, z = 0;
};
V3 operator+(V3 a, V3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
V3 operator-(V3 a, V3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
V3 operator*(double s, V3 a) { return {s * a.x, s * a.y, s * a.z}; }
double dot(V3 a, V3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
V3 cross(V3 a, V3 b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
V3 normalized(V3 a) { return (1.0 / std::sqrt(dot(a, a))) * a; }

constexpr double kPi = 3.14159265358979323846;

struct Groove {
  double s;      ///< position along the spine from p0, m
  double width;  ///< gaussian half-width, m
  double depth;  ///< fraction of the radius
};

struct TubeSpec {
  const char* name;
  V3 p0, p1;        ///< spine end points, link frame, m
  V3 u_hint;        ///< direction of the first cross-section axis
  double ru, rv;    ///< cross-section semi-axes along u and v, m
  double cap;       ///< end cap length, m
  double exponent;  ///< superellipse exponent (2 = ellipse, larger = boxier)
  std::vector<Groove> grooves;
};

struct Mesh {
  std::vector<V3> v;
  std::vector<std::array<std::uint32_t, 3>> f;
};

double spow(double c, double e) { return (c < 0 ? -1.0 : 1.0) * std::pow(std::abs(c), e); }

// Rings from pole to pole: kCap rings per cap (angle-spaced), kBody rings along the spine.
Mesh tube(const TubeSpec& t) {
  constexpr int kPhi = 32, kCap = 6, kBody = 66;
  const V3 axis = t.p1 - t.p0;
  const double L = std::sqrt(dot(axis, axis));
  const V3 w = normalized(axis);
  const V3 u = normalized(t.u_hint - dot(t.u_hint, w) * w);
  const V3 v = cross(w, u);
  Mesh m;
  // Profile: (s along spine, radius scale).
  std::vector<std::pair<double, double>> prof;
  for (int i = 1; i <= kCap; ++i) {
    const double a = 0.5 * kPi * i / kCap;  // from pole towards the equator
    prof.emplace_back(-t.cap * std::cos(a), std::sin(a));
  }
  for (int i = 1; i < kBody; ++i) prof.emplace_back(L * i / kBody, 1.0);
  for (int i = kCap; i >= 1; --i) {
    const double a = 0.5 * kPi * i / kCap;
    prof.emplace_back(L + t.cap * std::cos(a), std::sin(a));
  }
  for (auto& [s, r] : prof) {
    if (s < 0.0 || s > L) continue;
    for (const Groove& g : t.grooves)
      r *= 1.0 - g.depth * std::exp(-std::pow((s - g.s) / g.width, 2));
  }
  m.v.push_back(t.p0 + (-t.cap) * w);  // pole 0
  for (const auto& [s, r] : prof) {
    for (int j = 0; j < kPhi; ++j) {
      const double phi = 2.0 * kPi * j / kPhi;
      const double e = 2.0 / t.exponent;
      const double cu = t.ru * r * spow(std::cos(phi), e);
      const double cv = t.rv * r * spow(std::sin(phi), e);
      m.v.push_back(t.p0 + s * w + cu * u + cv * v);
    }
  }
  m.v.push_back(t.p1 + t.cap * w);  // pole 1
  const auto rings = static_cast<std::uint32_t>(prof.size());
  auto at = [&](std::uint32_t ring, int j) {
    return 1 + ring * kPhi + static_cast<std::uint32_t>((j + kPhi) % kPhi);
  };
  for (int j = 0; j < kPhi; ++j) m.f.push_back({0, at(0, j + 1), at(0, j)});
  for (std::uint32_t r = 0; r + 1 < rings; ++r) {
    for (int j = 0; j < kPhi; ++j) {
      m.f.push_back({at(r, j), at(r, j + 1), at(r + 1, j + 1)});
      m.f.push_back({at(r, j), at(r + 1, j + 1), at(r + 1, j)});
    }
  }
  const auto last = static_cast<std::uint32_t>(m.v.size() - 1);
  for (int j = 0; j < kPhi; ++j) m.f.push_back({last, at(rings - 1, j), at(rings - 1, j + 1)});
  return m;
}

bool write_stl(const std::string& path, const Mesh& m, const char* name) {
  std::FILE* fp = std::fopen(path.c_str(), "wb");
  if (fp == nullptr) return false;
  char header[80] = {};
  std::snprintf(header, sizeof header, "vigil-cellgen %s", name);
  bool ok = std::fwrite(header, 1, 80, fp) == 80;
  const auto n = static_cast<std::uint32_t>(m.f.size());
  ok = ok && std::fwrite(&n, 4, 1, fp) == 1;
  for (const auto& f : m.f) {
    const V3 a = m.v[f[0]], b = m.v[f[1]], c = m.v[f[2]];
    const V3 nrm = normalized(cross(b - a, c - a));
    const float data[12] = {float(nrm.x), float(nrm.y), float(nrm.z), float(a.x),
                            float(a.y),   float(a.z),   float(b.x),   float(b.y),
                            float(b.z),   float(c.x),   float(c.y),   float(c.z)};
    const std::uint16_t attr = 0;
    ok = ok && std::fwrite(data, sizeof data, 1, fp) == 1 && std::fwrite(&attr, 2, 1, fp) == 1;
  }
  return std::fclose(fp) == 0 && ok;
}

}  // namespace

int main(int argc, char** argv) {
  // docs/cli.md: --help to stdout, exit 0, nothing written; a bad option or a missing folder
  // argument exits 2 with one line on stderr.
  if (argc == 2 && (std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0)) {
    std::printf(
        "usage: vigil-cellgen MESHES_DIR\n"
        "Writes the reference cell's arm link meshes (link1.stl .. link4.stl, binary STL) into\n"
        "MESHES_DIR, which must exist. The shipped files in common/cell/reference/meshes/ were "
        "made\n"
        "with it; run it only to change the arm's shapes (docs/cell.md).\n"
        "Exit status: 0 written, 1 a file could not be written, 2 bad arguments.\n");
    return 0;
  }
  if (argc != 2 || argv[1][0] == '-' || argv[1][0] == '\0') {
    std::fprintf(stderr, "vigil-cellgen: %s (see vigil-cellgen --help)\n",
                 argc != 2 ? "expected one argument, the meshes folder" : "unknown option");
    return 2;
  }
  const std::string dir = argv[1];
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) {
    std::fprintf(stderr, "vigil-cellgen: %s: no such folder\n", dir.c_str());
    return 2;
  }
  // Link frames: docs/cell.md "Arm link frames". Dimensions in metres.
  const std::vector<TubeSpec> specs = {
      // link1, turret: from the base top up to and around the shoulder (J2) axis.
      {"link1",
       {0.0, 0.0, 0.245},
       {0.04, 0.0, 0.335},
       {0, 1, 0},
       0.085,
       0.092,
       0.05,
       3.0,
       {{0.04, 0.010, 0.06}}},
      // link2, upper arm: J2 axis (origin) to J3 axis (x = a2), lateral along link z.
      {"link2",
       {0.0, 0.0, 0.0},
       {0.27, 0.0, 0.0},
       {0, 1, 0},
       0.052,
       0.066,
       0.062,
       3.0,
       {{0.085, 0.012, 0.07}, {0.135, 0.012, 0.07}, {0.185, 0.012, 0.07}}},
      // link3, elbow housing: J3 axis (origin) towards the forearm root (x = a3, y up the forearm).
      {"link3",
       {0.0, 0.0, 0.0},
       {0.09, 0.06, 0.0},
       {0, 0, 1},
       0.064,
       0.056,
       0.056,
       3.0,
       {{0.055, 0.008, 0.06}}},
      // link4, forearm tube along link z, ending below the wrist centre (z = d4 = 0.295).
      {"link4",
       {0.0, 0.0, 0.08},
       {0.0, 0.0, 0.208},
       {1, 0, 0},
       0.042,
       0.042,
       0.03,
       2.0,
       {{0.025, 0.008, 0.08}, {0.06, 0.008, 0.08}, {0.095, 0.008, 0.08}}},
  };
  for (const TubeSpec& s : specs) {
    const Mesh m = tube(s);
    const std::string path = dir + "/" + s.name + ".stl";
    if (!write_stl(path, m, s.name)) {
      std::fprintf(stderr, "vigil-cellgen: cannot write %s\n", path.c_str());
      return 1;
    }
    std::printf("%s: %zu vertices, %zu triangles\n", path.c_str(), m.v.size(), m.f.size());
  }
  return 0;
}
