// Cell fingerprint (fingerprint.hpp): canonical text, then SHA-256 (OpenSSL libcrypto).
#include "vigil/cell/fingerprint.hpp"

#include <openssl/evp.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <sstream>
#include <utility>
#include <vector>

namespace vigil::cell {
namespace {

/// Sections of params.yaml the watchdog's decisions depend on (docs/cell.md).
constexpr const char* kSafetySections[] = {"controller", "heartbeat", "native_obstacles", "link",
                                           "watchdog"};

Result<CellFingerprint, FingerprintError> sha256(const std::string& data) {
  CellFingerprint f;
  unsigned int n = 0;
  if (EVP_Digest(data.data(), data.size(), f.sha256.data(), &n, EVP_sha256(), nullptr) != 1 ||
      n != kFingerprintBytes) {
    return FingerprintError{"SHA-256 failed (OpenSSL EVP_Digest)"};
  }
  return f;
}

/// Exact decimal text of a double (round-trips), so equal values give equal text.
std::string num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

void put_iso(std::ostringstream& o, const Iso3& T) {
  const auto& m = T.matrix();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) o << ' ' << num(m(r, c));
  }
}

const char* kind_name(ShapeKind k) {
  switch (k) {
    case ShapeKind::Sphere:
      return "sphere";
    case ShapeKind::Box:
      return "box";
    case ShapeKind::Cylinder:
      return "cylinder";
    case ShapeKind::Mesh:
      return "mesh";
  }
  return "unknown";
}

Result<std::string, FingerprintError> file_sha256_hex(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in)
    return FingerprintError{file.string() + ": cannot read the mesh for the cell fingerprint"};
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) return FingerprintError{file.string() + ": read error (cell fingerprint)"};
  auto h = sha256(bytes);
  if (!h) return h.error();
  return h->hex();
}

/// Canonical text of a YAML node: structure and scalar text only (no comments, no layout,
/// no flow/block style), keys in file order.
void canonical(const YAML::Node& n, std::string& out) {
  switch (n.Type()) {
    case YAML::NodeType::Undefined:
    case YAML::NodeType::Null:
      out += "~";
      return;
    case YAML::NodeType::Scalar:
      out += '"';
      for (char c : n.Scalar()) {
        if (c == '"' || c == '\\') out += '\\';
        out += c;
      }
      out += '"';
      return;
    case YAML::NodeType::Sequence:
      out += '[';
      for (const auto& item : n) {
        canonical(item, out);
        out += ',';
      }
      out += ']';
      return;
    case YAML::NodeType::Map:
      out += '{';
      for (const auto& kv : n) {
        canonical(kv.first, out);
        out += ':';
        canonical(kv.second, out);
        out += ',';
      }
      out += '}';
      return;
  }
}

Result<std::string, FingerprintError> params_text(const std::filesystem::path& file) {
  std::error_code ec;
  if (file.empty() || !std::filesystem::exists(file, ec)) return std::string("params: none\n");
  YAML::Node root;
  try {
    root = YAML::LoadFile(file.string());
  } catch (const YAML::Exception& e) {
    return FingerprintError{file.string() + ": " + e.what() + " (cell fingerprint)"};
  }
  std::string out = "params:\n";
  for (const char* section : kSafetySections) {
    YAML::Node node = root.IsMap() ? YAML::Clone(root[section]) : YAML::Node();
    // The start pose is not part of the safety model (the watchdog reads the pose from the
    // state): a scenario's params copy that only sets it fingerprints like its base.
    if (std::string(section) == "controller" && node.IsMap()) {
      node.remove("initial_joints_deg");
      if (node.size() == 0) node = YAML::Node();
    }
    out += std::string(section) + ": ";
    canonical(node, out);
    out += "\n";
  }
  return out;
}

}  // namespace

std::string CellFingerprint::hex() const {
  static constexpr char kDigits[] = "0123456789abcdef";
  std::string s;
  s.reserve(2 * sha256.size());
  for (std::uint8_t b : sha256) {
    s += kDigits[b >> 4];
    s += kDigits[b & 0xF];
  }
  return s;
}

bool CellFingerprint::empty() const noexcept {
  return std::all_of(sha256.begin(), sha256.end(), [](std::uint8_t b) { return b == 0; });
}

std::array<char, kCellLabelChars> cell_label(const std::filesystem::path& cell_dir) {
  std::error_code ec;
  std::filesystem::path p = std::filesystem::absolute(cell_dir, ec);
  if (ec) p = cell_dir;
  std::string text = p.lexically_normal().string();
  while (text.size() > 1 && text.back() == '/') text.pop_back();
  constexpr std::size_t kRoom = kCellLabelChars - 1;
  if (text.size() > kRoom) text = "..." + text.substr(text.size() - (kRoom - 3));
  std::array<char, kCellLabelChars> out{};
  std::copy(text.begin(), text.end(), out.begin());
  return out;
}

std::string label_text(const std::array<char, kCellLabelChars>& label) {
  const auto end = std::find(label.begin(), label.end(), '\0');
  return std::string(label.begin(), end);
}

Result<std::string, FingerprintError> fingerprint_text(const CellModel& cell,
                                                       const std::filesystem::path& params_file) {
  std::ostringstream o;
  o << "vigil cell fingerprint v1\n";
  o << "links " << cell.tree.link_count << " dof " << cell.tree.dof << "\n";
  for (std::size_t i = 0; i < cell.tree.joints.size(); ++i) {
    const kinematics::TreeJoint& j = cell.tree.joints[i];
    o << "joint " << static_cast<int>(j.type) << ' ' << j.parent_link << ' ' << j.child_link << ' '
      << j.q_index;
    put_iso(o, j.T_parent_joint);
    o << " axis " << num(j.axis.x()) << ' ' << num(j.axis.y()) << ' ' << num(j.axis.z())
      << " limits " << num(j.lower) << ' ' << num(j.upper) << ' ' << (j.continuous ? 1 : 0)
      << " velocity " << num(j.velocity_limit) << "\n";
  }
  for (std::size_t i = 0; i < cell.joint_names.size(); ++i)
    o << "q " << i << ' ' << cell.joint_names[i] << "\n";
  o << "tool_link " << cell.tool_link << " table_q " << cell.table_q_index << "\nhome";
  for (Scalar v : cell.home) o << ' ' << num(v);
  o << "\n";
  for (std::size_t i = 0; i < cell.links.size(); ++i) {
    const LinkSpec& l = cell.links[i];
    o << "link " << i << ' ' << l.name << ' ' << l.collision.size() << "\n";
    for (const ShapeSpec& s : l.collision) {
      o << "  " << kind_name(s.kind);
      put_iso(o, s.T_link_shape);
      o << " r " << num(s.radius) << " len " << num(s.length) << " size " << num(s.size.x()) << ' '
        << num(s.size.y()) << ' ' << num(s.size.z());
      if (s.kind == ShapeKind::Mesh) {
        auto h = file_sha256_hex(s.mesh_file);
        if (!h) return h.error();
        o << " scale " << num(s.mesh_scale.x()) << ' ' << num(s.mesh_scale.y()) << ' '
          << num(s.mesh_scale.z()) << " mesh-sha256 " << *h;
      }
      o << "\n";
    }
  }
  std::vector<std::pair<int, int>> pairs;
  for (auto [a, b] : cell.disabled_pairs) pairs.emplace_back(std::min(a, b), std::max(a, b));
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  for (auto [a, b] : pairs) o << "disabled " << a << ' ' << b << "\n";
  auto p = params_text(params_file);
  if (!p) return p.error();
  o << *p;
  return o.str();
}

Result<CellFingerprint, FingerprintError> cell_fingerprint(
    const CellModel& cell, const std::filesystem::path& params_file) {
  auto text = fingerprint_text(cell, params_file);
  if (!text) return text.error();
  return sha256(*text);
}

}  // namespace vigil::cell
