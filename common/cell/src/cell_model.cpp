// Cell loader: URDF (tinyxml2 pre-parse for line numbers, then urdfdom), SRDF (tinyxml2),
// kinematic tree, collision shapes, and the arm's DH model derived from and checked against
// the URDF chain.
#include "vigil/cell/cell_model.hpp"

#include "vigil/core/data_dir.hpp"
#include "vigil/core/random.hpp"
#include "vigil/core/text_file.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <console_bridge/console.h>
#include <tinyxml2.h>
#include <urdf_parser/urdf_parser.h>

namespace vigil::cell {

const char* to_string(CellError e) noexcept {
  switch (e) {
    case CellError::FileNotFound:
      return "FileNotFound";
    case CellError::UrdfParse:
      return "UrdfParse";
    case CellError::UrdfStructure:
      return "UrdfStructure";
    case CellError::SrdfParse:
      return "SrdfParse";
    case CellError::MeshNotFound:
      return "MeshNotFound";
  }
  return "Unknown";
}

int CellModel::link_index(const std::string& link_name) const noexcept {
  for (std::size_t i = 0; i < links.size(); ++i) {
    if (links[i].name == link_name) return static_cast<int>(i);
  }
  return -1;
}

bool CellModel::adjacent(int link_a, int link_b) const noexcept {
  for (const kinematics::TreeJoint& j : tree.joints) {
    if ((j.parent_link == link_a && j.child_link == link_b) ||
        (j.parent_link == link_b && j.child_link == link_a)) {
      return true;
    }
  }
  return false;
}

bool CellModel::collision_disabled(int link_a, int link_b) const noexcept {
  if (link_a == link_b || adjacent(link_a, link_b)) return true;
  return std::any_of(disabled_pairs.begin(), disabled_pairs.end(),
                     [&](const std::pair<int, int>& p) {
                       return (p.first == link_a && p.second == link_b) ||
                              (p.first == link_b && p.second == link_a);
                     });
}

std::filesystem::path reference_cell_dir() {
  if (const char* env = std::getenv("VIGIL_CELL_DIR"); env != nullptr && env[0] != '\0') {
    return std::filesystem::path(env);
  }
  return core::data_dir_candidate().path / "cell" / "reference";
}

namespace {

using Err = Error<CellError>;
using CellResult = Result<CellModel, Err>;

Err fail(CellError code, std::string message) { return Err{code, std::move(message)}; }

std::string where(const std::filesystem::path& file, int line) {
  return line > 0 ? file.string() + ":" + std::to_string(line) : file.string();
}

// Collects urdfdom's console_bridge messages instead of printing them.
class CaptureOutput : public console_bridge::OutputHandler {
 public:
  CaptureOutput() : previous_(console_bridge::getOutputHandler()) {
    console_bridge::useOutputHandler(this);
  }
  ~CaptureOutput() override { console_bridge::useOutputHandler(previous_); }
  CaptureOutput(const CaptureOutput&) = delete;
  CaptureOutput& operator=(const CaptureOutput&) = delete;
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN) {
      if (!text_.empty()) text_ += "; ";
      text_ += text;
    }
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR) errors_ = true;
  }
  [[nodiscard]] const std::string& text() const { return text_; }
  /// urdfdom logs an error and drops the element (e.g. a collision with a bad size) but may
  /// still return a model: any error means the model is not what the file says.
  [[nodiscard]] bool errors() const { return errors_; }

 private:
  console_bridge::OutputHandler* previous_;
  std::string text_;
  bool errors_ = false;
};

// Line numbers of URDF elements by name, from the tinyxml2 pre-parse.
struct UrdfLines {
  std::map<std::string, int> link, joint, mesh_by_link;
};

// The value under a name, or 0 when absent (a line number 0 means "line unknown").
int lookup(const std::map<std::string, int>& by_name, const std::string& name) {
  const auto it = by_name.find(name);
  return it == by_name.end() ? 0 : it->second;
}

// The joints of the pre-parse by child link: what the tree checks walk.
struct JointParents {
  std::map<std::string, std::string> parent_of;  // child link -> parent link
  std::map<std::string, std::string> joint_of;   // child link -> joint name
};

// Records each <link>'s line and its mesh collisions' lines; names must be present and unique.
Status<Err> collect_links(const std::filesystem::path& file, const tinyxml2::XMLElement* robot,
                          UrdfLines& lines) {
  for (const auto* l = robot->FirstChildElement("link"); l != nullptr;
       l = l->NextSiblingElement("link")) {
    const char* name = l->Attribute("name");
    if (name == nullptr)
      return fail(CellError::UrdfParse, where(file, l->GetLineNum()) + ": <link> without a name");
    if (lines.link.count(name) != 0) {
      return fail(CellError::UrdfParse, where(file, l->GetLineNum()) + ": duplicate link '" + name +
                                            "' (first on line " + std::to_string(lines.link[name]) +
                                            ")");
    }
    lines.link[name] = l->GetLineNum();
    for (const auto* c = l->FirstChildElement("collision"); c != nullptr;
         c = c->NextSiblingElement("collision")) {
      const auto* g = c->FirstChildElement("geometry");
      const auto* m = g != nullptr ? g->FirstChildElement("mesh") : nullptr;
      if (m != nullptr && m->Attribute("filename") != nullptr) {
        lines.mesh_by_link[std::string(name) + "|" + m->Attribute("filename")] = m->GetLineNum();
      }
    }
  }
  return {};
}

// Vigil supports fixed, revolute, continuous and prismatic joints; `at` is "file:line".
Status<Err> check_joint_type(const std::string& at, const std::string& joint, const char* type) {
  const std::string t = type != nullptr ? type : "";
  if (t == "planar" || t == "floating") {
    return fail(CellError::UrdfStructure,
                at + ": joint '" + joint + "' has type '" + t +
                    "': Vigil supports fixed, revolute, continuous and prismatic joints");
  }
  if (t != "fixed" && t != "revolute" && t != "continuous" && t != "prismatic") {
    return fail(CellError::UrdfParse, at + ": joint '" + joint + "' has unknown type '" + t + "'");
  }
  return {};
}

// One <joint>: a unique name, known parent and child links, one parent per link, a known type.
Status<Err> collect_joint(const std::filesystem::path& file, const tinyxml2::XMLElement* j,
                          UrdfLines& lines, JointParents& tree) {
  const char* name = j->Attribute("name");
  const std::string jn = name != nullptr ? name : "";
  const std::string at = where(file, j->GetLineNum());
  if (jn.empty()) return fail(CellError::UrdfParse, at + ": <joint> without a name");
  if (lines.joint.count(jn) != 0)
    return fail(CellError::UrdfParse, at + ": duplicate joint '" + jn + "'");
  lines.joint[jn] = j->GetLineNum();
  const auto* pe = j->FirstChildElement("parent");
  const auto* ce = j->FirstChildElement("child");
  const char* pl = pe != nullptr ? pe->Attribute("link") : nullptr;
  const char* cl = ce != nullptr ? ce->Attribute("link") : nullptr;
  if (pl == nullptr || cl == nullptr) {
    return fail(CellError::UrdfParse,
                at + ": joint '" + jn + "' needs <parent link=...> and <child link=...>");
  }
  for (const char* ln : {pl, cl}) {
    if (lines.link.count(ln) == 0) {
      return fail(CellError::UrdfParse,
                  at + ": joint '" + jn + "' names unknown link '" + ln + "'");
    }
  }
  if (tree.parent_of.count(cl) != 0) {
    return fail(CellError::UrdfParse, at + ": link '" + std::string(cl) +
                                          "' has two parent joints ('" + tree.joint_of[cl] +
                                          "' and '" + jn + "')");
  }
  tree.parent_of[cl] = pl;
  tree.joint_of[cl] = jn;
  return check_joint_type(at, jn, j->Attribute("type"));
}

// Every link has a parent joint: the joints form a cycle. Names the joint (and its line) that
// closes it, walking up from the first link in document order.
Err cycle_error(const std::filesystem::path& file, const tinyxml2::XMLElement* robot,
                const UrdfLines& lines, const JointParents& tree) {
  std::string at = robot->FirstChildElement("link")->Attribute("name");
  std::set<std::string> seen;
  while (seen.insert(at).second) at = tree.parent_of.at(at);
  const std::string& jn = tree.joint_of.at(at);
  return fail(CellError::UrdfParse, where(file, lookup(lines.joint, jn)) + ": joint '" + jn +
                                        "' closes a cycle of joints through link '" + at +
                                        "': the link tree has no root link");
}

// More than one link without a parent: points at the root that comes second in the file.
Err roots_error(const std::filesystem::path& file, const UrdfLines& lines,
                const std::vector<std::string>& roots) {
  std::string list;
  for (const auto& r : roots) list += (list.empty() ? "" : ", ") + r;
  int first_line = lookup(lines.link, roots[0]);
  for (const auto& r : roots) first_line = std::min(first_line, lookup(lines.link, r));
  int stray = 0;
  for (const auto& r : roots) {
    const int l = lookup(lines.link, r);
    if (l != first_line && (stray == 0 || l < stray)) stray = l;
  }
  return fail(CellError::UrdfParse, where(file, stray) +
                                        ": the link tree needs exactly one root link, found " +
                                        std::to_string(roots.size()) + ": " + list);
}

// Checked here (with lines) so urdfdom's own failure paths, which leak, are never taken: one
// root, and every link reaches it (no cycle).
Status<Err> check_one_root(const std::filesystem::path& file, const tinyxml2::XMLElement* robot,
                           const UrdfLines& lines, const JointParents& tree) {
  std::vector<std::string> roots;
  for (const auto& [ln, line] : lines.link) {
    if (tree.parent_of.count(ln) == 0) roots.push_back(ln);
  }
  if (roots.empty()) return cycle_error(file, robot, lines, tree);
  if (roots.size() != 1) return roots_error(file, lines, roots);
  for (const auto& [ln, line] : lines.link) {
    std::string at = ln;
    std::size_t steps = 0;
    while (tree.parent_of.count(at) != 0 && steps <= lines.link.size()) {
      at = tree.parent_of.at(at);
      ++steps;
    }
    if (at != roots[0]) {
      return fail(CellError::UrdfParse, where(file, line) + ": link '" + ln +
                                            "' is in a cycle of joints, not below the root");
    }
  }
  return {};
}

Result<UrdfLines, Err> preparse_urdf(const std::filesystem::path& file, const std::string& xml) {
  tinyxml2::XMLDocument doc;
  if (doc.Parse(xml.c_str(), xml.size()) != tinyxml2::XML_SUCCESS) {
    return fail(CellError::UrdfParse, where(file, doc.ErrorLineNum()) + ": XML error: " +
                                          std::string(doc.ErrorStr() ? doc.ErrorStr() : ""));
  }
  const tinyxml2::XMLElement* robot = doc.FirstChildElement("robot");
  if (robot == nullptr)
    return fail(CellError::UrdfParse, where(file, 1) + ": no <robot> root element");
  if (robot->FirstChildElement("link") == nullptr) {
    return fail(CellError::UrdfParse, where(file, robot->GetLineNum()) + ": <robot> has no <link>");
  }
  UrdfLines lines;
  if (auto s = collect_links(file, robot, lines); !s) return s.error();
  JointParents tree;
  for (const auto* j = robot->FirstChildElement("joint"); j != nullptr;
       j = j->NextSiblingElement("joint")) {
    if (auto s = collect_joint(file, j, lines, tree); !s) return s.error();
  }
  if (auto s = check_one_root(file, robot, lines, tree); !s) return s.error();
  return lines;
}

Iso3 to_iso(const urdf::Pose& p) {
  Iso3 T = Iso3::Identity();
  T.translation() = Vec3(p.position.x, p.position.y, p.position.z);
  Quat q(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z);
  if (q.norm() < 1e-12) q = Quat::Identity();
  T.linear() = q.normalized().toRotationMatrix();
  return T;
}

// SRDF content before the names are resolved against the URDF.
struct SrdfData {
  std::string chain_base = "base_link", chain_tip;
  int chain_line = 0;
  struct Pair {
    std::string a, b;
    int line;
  };
  std::vector<Pair> disabled;
  struct HomeValue {
    std::string joint;
    Scalar value;
    int line;
  };
  std::vector<HomeValue> home;
};

Result<SrdfData, Err> parse_srdf(const std::filesystem::path& file) {
  SrdfData data;
  if (file.empty()) return data;
  auto text = read_text_file(file, kMaxCellFileBytes);
  if (!text) return fail(CellError::FileNotFound, "SRDF " + text.error().message);
  const std::string& xml = *text;
  tinyxml2::XMLDocument doc;
  if (doc.Parse(xml.c_str(), xml.size()) != tinyxml2::XML_SUCCESS) {
    return fail(CellError::SrdfParse, where(file, doc.ErrorLineNum()) + ": XML error: " +
                                          std::string(doc.ErrorStr() ? doc.ErrorStr() : ""));
  }
  const tinyxml2::XMLElement* robot = doc.FirstChildElement("robot");
  if (robot == nullptr)
    return fail(CellError::SrdfParse, file.string() + ": no <robot> root element");
  for (const auto* g = robot->FirstChildElement("group"); g != nullptr;
       g = g->NextSiblingElement("group")) {
    const char* name = g->Attribute("name");
    if (name == nullptr || std::string(name) != "arm") continue;
    const auto* chain = g->FirstChildElement("chain");
    if (chain == nullptr || chain->Attribute("base_link") == nullptr ||
        chain->Attribute("tip_link") == nullptr) {
      return fail(CellError::SrdfParse,
                  where(file, g->GetLineNum()) +
                      ": group 'arm' needs <chain base_link=\"...\" tip_link=\"...\"/>");
    }
    data.chain_base = chain->Attribute("base_link");
    data.chain_tip = chain->Attribute("tip_link");
    data.chain_line = chain->GetLineNum();
  }
  for (const auto* d = robot->FirstChildElement("disable_collisions"); d != nullptr;
       d = d->NextSiblingElement("disable_collisions")) {
    const char* a = d->Attribute("link1");
    const char* b = d->Attribute("link2");
    if (a == nullptr || b == nullptr) {
      return fail(CellError::SrdfParse,
                  where(file, d->GetLineNum()) + ": disable_collisions needs link1 and link2");
    }
    data.disabled.push_back({a, b, d->GetLineNum()});
  }
  for (const auto* s = robot->FirstChildElement("group_state"); s != nullptr;
       s = s->NextSiblingElement("group_state")) {
    const char* name = s->Attribute("name");
    if (name == nullptr || std::string(name) != "home") continue;
    for (const auto* j = s->FirstChildElement("joint"); j != nullptr;
         j = j->NextSiblingElement("joint")) {
      const char* jn = j->Attribute("name");
      double v = 0.0;
      if (jn == nullptr || j->QueryDoubleAttribute("value", &v) != tinyxml2::XML_SUCCESS ||
          !std::isfinite(v)) {
        return fail(CellError::SrdfParse,
                    where(file, j->GetLineNum()) +
                        ": group_state 'home' joint needs a name and a numeric value");
      }
      data.home.push_back({jn, v, j->GetLineNum()});
    }
  }
  return data;
}

std::string fmt(const char* f, double a, double b = 0, double c = 0) {
  char buf[160];
  std::snprintf(buf, sizeof buf, f, a, b, c);
  return buf;
}

// Identifies the DH lengths from the joint axes at q = 0 (in the arm base frame), under the
// documented zero-pose convention (J2/J3/J5 axes along base y, J1/J4 along base z, upper arm
// along +x). The FK check afterwards rejects anything that does not follow the convention.
kinematics::DhParams identify_dh(const std::array<Iso3, kArmJoints>& T_base_joint,
                                 const Iso3& T_base_flange) {
  kinematics::DhParams p;
  const Vec3 j2 = T_base_joint[1].translation(), j3 = T_base_joint[2].translation();
  const Vec3 j4 = T_base_joint[3].translation(), j5 = T_base_joint[4].translation();
  p.a1 = j2.x();
  p.d1 = j2.z();
  p.a2 = j3.x() - j2.x();
  p.a3 = j3.x() - j4.x();
  p.d4 = j5.z() - p.d1;
  p.d6 = T_base_flange.translation().z() - j5.z();
  return p;
}

}  // namespace

CellResult load_cell(const std::filesystem::path& dir) {
  std::error_code ec;
  if (std::filesystem::is_regular_file(dir, ec)) {
    std::filesystem::path srdf = dir;
    srdf.replace_extension(".srdf");
    return load_cell(dir, std::filesystem::exists(srdf, ec) ? srdf : std::filesystem::path());
  }
  if (!std::filesystem::is_directory(dir, ec)) {
    // The default cell lives in the data folder: when that is missing, say so (and how to fix it).
    if (dir == reference_cell_dir()) {
      if (auto data = core::data_dir(); !data) {
        return fail(CellError::FileNotFound,
                    dir.string() + ": no reference cell: " + data.error().message);
      }
    }
    return fail(CellError::FileNotFound, dir.string() + ": no such cell folder or URDF file");
  }
  const std::filesystem::path urdf = dir / "cell.urdf";
  const std::filesystem::path srdf = dir / "cell.srdf";
  return load_cell(urdf, std::filesystem::exists(srdf, ec) ? srdf : std::filesystem::path());
}

namespace {

// The cell's files and the pre-parse's line numbers: what the loader's steps name in errors.
struct Source {
  std::filesystem::path urdf_file, srdf_file;
  UrdfLines lines;
  [[nodiscard]] std::string at_link(const std::string& name) const {
    return where(urdf_file, lookup(lines.link, name));
  }
  [[nodiscard]] std::string at_joint(const std::string& name) const {
    return where(urdf_file, lookup(lines.joint, name));
  }
};

// The URDF's text; the SRDF is only checked for being readable here, so a bad SRDF path fails
// fast, whatever the URDF holds.
Result<std::string, Err> read_urdf_text(const Source& src) {
  auto text = read_text_file(src.urdf_file, kMaxCellFileBytes);
  if (!text) return fail(CellError::FileNotFound, "URDF " + text.error().message);
  if (!src.srdf_file.empty()) {
    auto srdf_text = read_text_file(src.srdf_file, kMaxCellFileBytes);
    if (!srdf_text) return fail(CellError::FileNotFound, "SRDF " + srdf_text.error().message);
  }
  return std::move(text).value();
}

// urdfdom's model, with its console messages captured into the error.
Result<urdf::ModelInterfaceSharedPtr, Err> parse_urdfdom(const std::filesystem::path& urdf_file,
                                                         const std::string& xml) {
  urdf::ModelInterfaceSharedPtr model;
  CaptureOutput capture;
  std::string thrown;
  try {
    model = urdf::parseURDF(xml);
  } catch (const std::exception& e) {  // urdfdom may throw on malformed numbers
    thrown = e.what();
  } catch (...) {
    thrown = "unknown exception";
  }
  if (!model) {
    if (!thrown.empty()) {
      return fail(CellError::UrdfParse, urdf_file.string() +
                                            ": urdfdom rejected the model: " + thrown +
                                            (capture.text().empty() ? "" : "; " + capture.text()));
    }
    return fail(CellError::UrdfParse,
                urdf_file.string() + ": urdfdom rejected the model: " +
                    (capture.text().empty() ? "(no message)" : capture.text()));
  }
  if (capture.errors()) {
    return fail(
        CellError::UrdfParse,
        urdf_file.string() + ": urdfdom dropped elements it could not parse: " + capture.text());
  }
  return model;
}

// Links in breadth-first (topological) order from the root, and each link's index in it.
struct LinkOrder {
  std::vector<urdf::LinkConstSharedPtr> order;
  std::map<std::string, int> index;
};

Result<LinkOrder, Err> link_order(const std::filesystem::path& urdf_file,
                                  const urdf::ModelInterface& model) {
  urdf::LinkConstSharedPtr root = model.getRoot();
  if (!root) return fail(CellError::UrdfStructure, urdf_file.string() + ": no root link");
  LinkOrder links;
  links.order.push_back(root);
  for (std::size_t i = 0; i < links.order.size(); ++i) {
    for (const auto& child : links.order[i]->child_links) links.order.push_back(child);
  }
  if (links.order.size() > kMaxLinks) {
    return fail(CellError::UrdfStructure,
                urdf_file.string() + ": " + std::to_string(links.order.size()) +
                    " links, Vigil supports at most " + std::to_string(kMaxLinks));
  }
  for (std::size_t i = 0; i < links.order.size(); ++i) {
    links.index[links.order[i]->name] = static_cast<int>(i);
  }
  return links;
}

// The arm: its chain's end links, where the chain was named, and its movable joints base to tip.
struct ArmChain {
  std::string base, tip, named_at;
  std::vector<urdf::JointConstSharedPtr> joints;
};

// The movable joints from the chain's tip up to its base, in base-to-tip order.
Result<std::vector<urdf::JointConstSharedPtr>, Err> chain_joints(const ArmChain& chain,
                                                                 const LinkOrder& links) {
  std::vector<urdf::JointConstSharedPtr> up;
  urdf::LinkConstSharedPtr l =
      links.order[static_cast<std::size_t>(lookup(links.index, chain.tip))];
  while (l && l->name != chain.base) {
    if (!l->parent_joint) {
      return fail(CellError::UrdfStructure, chain.named_at + ": link '" + chain.tip +
                                                "' is not below '" + chain.base +
                                                "' in the URDF tree");
    }
    if (l->parent_joint->type != urdf::Joint::FIXED) up.push_back(l->parent_joint);
    l = l->getParent();
  }
  return std::vector<urdf::JointConstSharedPtr>(up.rbegin(), up.rend());
}

// Arm chain: SRDF group "arm" or, without one, base_link -> tcp; six revolute joints.
Result<ArmChain, Err> arm_chain(const Source& src, const SrdfData& srdf, const LinkOrder& links) {
  ArmChain chain;
  chain.base = srdf.chain_base;
  chain.tip = srdf.chain_tip.empty() ? "tcp" : srdf.chain_tip;
  chain.named_at = srdf.chain_tip.empty()
                       ? src.urdf_file.string() + " (default arm chain base_link -> tcp)"
                       : where(src.srdf_file, srdf.chain_line);
  if (links.index.count(chain.base) == 0 || links.index.count(chain.tip) == 0) {
    return fail(CellError::UrdfStructure, chain.named_at + ": arm chain " + chain.base + " -> " +
                                              chain.tip + " names a link the URDF does not have");
  }
  auto joints = chain_joints(chain, links);
  if (!joints) return joints.error();
  chain.joints = std::move(joints).value();
  if (chain.joints.size() != kArmJoints) {
    return fail(CellError::UrdfStructure, "arm chain is not a Viper-class DH chain: " + chain.base +
                                              " -> " + chain.tip + " has " +
                                              std::to_string(chain.joints.size()) +
                                              " movable joints, expected 6 revolute");
  }
  for (const auto& j : chain.joints) {
    if (j->type != urdf::Joint::REVOLUTE && j->type != urdf::Joint::CONTINUOUS) {
      return fail(CellError::UrdfStructure, src.at_joint(j->name) +
                                                ": arm chain is not a Viper-class DH chain: "
                                                "joint '" +
                                                j->name + "' is not revolute");
    }
  }
  return chain;
}

// q indices: arm J1..J6, then the other movable joints in tree order.
Result<std::map<std::string, int>, Err> joint_q_indices(const Source& src, const ArmChain& chain,
                                                        const LinkOrder& links) {
  std::map<std::string, int> q_of;
  for (std::size_t i = 0; i < kArmJoints; ++i) q_of[chain.joints[i]->name] = static_cast<int>(i);
  int next_q = static_cast<int>(kArmJoints);
  for (std::size_t i = 1; i < links.order.size(); ++i) {
    const auto& j = links.order[i]->parent_joint;
    if (!j || j->type == urdf::Joint::FIXED || q_of.count(j->name) != 0) continue;
    if (next_q >= static_cast<int>(kMaxJoints)) {
      return fail(CellError::UrdfStructure, src.at_joint(j->name) + ": more than " +
                                                std::to_string(kMaxJoints) + " movable joints");
    }
    q_of[j->name] = next_q++;
  }
  return q_of;
}

Result<kinematics::JointType, Err> joint_type(const Source& src, const urdf::Joint& j) {
  switch (j.type) {
    case urdf::Joint::FIXED:
      return kinematics::JointType::Fixed;
    case urdf::Joint::REVOLUTE:
    case urdf::Joint::CONTINUOUS:
      return kinematics::JointType::Revolute;
    case urdf::Joint::PRISMATIC:
      return kinematics::JointType::Prismatic;
    default:
      return fail(CellError::UrdfStructure,
                  src.at_joint(j.name) + ": joint '" + j.name + "' has an unsupported type");
  }
}

// A movable joint's axis, q index, position limits (infinite when continuous) and speed limit.
Status<Err> movable_joint(const Source& src, const urdf::Joint& j, int q_index,
                          kinematics::TreeJoint& tj) {
  const Vec3 axis(j.axis.x, j.axis.y, j.axis.z);
  const std::string at = src.at_joint(j.name) + ": joint '" + j.name + "'";
  if (!(axis.norm() > 1e-9) || !axis.allFinite())
    return fail(CellError::UrdfStructure, at + " has a zero axis");
  tj.axis = axis.normalized();
  tj.q_index = static_cast<std::int16_t>(q_index);
  if (j.type == urdf::Joint::CONTINUOUS) {
    tj.continuous = true;
    tj.lower = -std::numeric_limits<Scalar>::infinity();
    tj.upper = std::numeric_limits<Scalar>::infinity();
  } else if (j.limits) {
    tj.lower = j.limits->lower;
    tj.upper = j.limits->upper;
    if (!(tj.lower <= tj.upper) || !std::isfinite(tj.lower) || !std::isfinite(tj.upper)) {
      return fail(CellError::UrdfStructure, at + " needs finite limits with lower <= upper");
    }
  }
  tj.velocity_limit = j.limits ? j.limits->velocity : 0.0;
  if (!(tj.velocity_limit > 0.0) || !std::isfinite(tj.velocity_limit)) {
    return fail(CellError::UrdfStructure,
                at + " needs <limit velocity=\"...\"> above 0 (rad/s or m/s)");
  }
  return {};
}

// The tree joint above link `i` (not the root) of the link order.
Result<kinematics::TreeJoint, Err> tree_joint(const Source& src, const LinkOrder& links,
                                              std::size_t i,
                                              const std::map<std::string, int>& q_of) {
  const auto& l = links.order[i];
  const urdf::Joint& j = *l->parent_joint;
  kinematics::TreeJoint tj;
  tj.parent_link = static_cast<std::int16_t>(lookup(links.index, l->getParent()->name));
  tj.child_link = static_cast<std::int16_t>(i);
  tj.T_parent_joint = to_iso(j.parent_to_joint_origin_transform);
  auto type = joint_type(src, j);
  if (!type) return type.error();
  tj.type = type.value();
  if (!tj.T_parent_joint.matrix().allFinite()) {
    return fail(CellError::UrdfStructure,
                src.at_joint(j.name) + ": joint '" + j.name + "' has a non-finite origin");
  }
  if (!(tj.T_parent_joint.translation().cwiseAbs().maxCoeff() <= kMaxCoordinateM)) {
    return fail(CellError::UrdfStructure, src.at_joint(j.name) + ": joint '" + j.name +
                                              "' origin is more than kMaxCoordinateM = " +
                                              std::to_string(kMaxCoordinateM) + " m away");
  }
  if (tj.type != kinematics::JointType::Fixed) {
    if (auto s = movable_joint(src, j, lookup(q_of, j.name), tj); !s) return s.error();
  }
  return tj;
}

// A mesh's file: relative to the URDF's folder, or file://; package:// is not resolved.
Result<std::filesystem::path, Err> mesh_path(const Source& src, const std::string& link,
                                             const urdf::Mesh& m) {
  auto ml = src.lines.mesh_by_link.find(link + "|" + m.filename);
  const std::string at =
      ml == src.lines.mesh_by_link.end() ? src.at_link(link) : where(src.urdf_file, ml->second);
  std::string fn = m.filename;
  if (fn.rfind("package://", 0) == 0) {
    return fail(CellError::MeshNotFound, at + ": mesh '" + fn + "' of link '" + link +
                                             "': package:// paths are not resolved; use a path "
                                             "relative to the URDF folder");
  }
  if (fn.rfind("file://", 0) == 0) fn = fn.substr(7);
  std::filesystem::path p(fn);
  if (p.is_relative()) p = src.urdf_file.parent_path() / p;
  p = p.lexically_normal();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(p, ec)) {
    return fail(CellError::MeshNotFound, at + ": mesh file '" + m.filename + "' of link '" + link +
                                             "' not found (looked for " + p.string() + ")");
  }
  return p;
}

// The shape kind and dimensions of one collision's URDF geometry.
Status<Err> shape_geometry(const Source& src, const std::string& link, const urdf::Geometry& g,
                           ShapeSpec& s) {
  switch (g.type) {
    case urdf::Geometry::SPHERE:
      s.kind = ShapeKind::Sphere;
      s.radius = static_cast<const urdf::Sphere&>(g).radius;
      return {};
    case urdf::Geometry::BOX: {
      s.kind = ShapeKind::Box;
      const auto& d = static_cast<const urdf::Box&>(g).dim;
      s.size = Vec3(d.x, d.y, d.z);
      return {};
    }
    case urdf::Geometry::CYLINDER: {
      s.kind = ShapeKind::Cylinder;
      const auto& cy = static_cast<const urdf::Cylinder&>(g);
      s.radius = cy.radius;
      s.length = cy.length;
      return {};
    }
    case urdf::Geometry::MESH: {
      s.kind = ShapeKind::Mesh;
      const auto& m = static_cast<const urdf::Mesh&>(g);
      s.mesh_scale = Vec3(m.scale.x, m.scale.y, m.scale.z);
      auto file = mesh_path(src, link, m);
      if (!file) return file.error();
      s.mesh_file = std::move(file).value();
      return {};
    }
    default:
      return fail(CellError::UrdfStructure,
                  src.at_link(link) + ": link '" + link + "' has an unsupported geometry");
  }
}

bool dimensions_positive(const ShapeSpec& s) {
  switch (s.kind) {
    case ShapeKind::Sphere:
      return std::isfinite(s.radius) && s.radius > 0.0;
    case ShapeKind::Box:
      return s.size.allFinite() && s.size.minCoeff() > 0.0;
    case ShapeKind::Cylinder:
      return std::isfinite(s.radius) && s.radius > 0.0 && std::isfinite(s.length) && s.length > 0.0;
    case ShapeKind::Mesh:
      return s.mesh_scale.allFinite() && s.mesh_scale.cwiseAbs().minCoeff() > 0.0;
    default:
      return false;
  }
}

// One collision element of `link`: its shape, finite and positive, within kMaxCoordinateM.
Result<ShapeSpec, Err> collision_shape(const Source& src, const std::string& link,
                                       const urdf::Collision& c) {
  ShapeSpec s;
  s.name = c.name;
  s.T_link_shape = to_iso(c.origin);
  if (auto g = shape_geometry(src, link, *c.geometry, s); !g) return g.error();
  const std::string at = src.at_link(link) + ": link '" + link + "' collision '" + s.name + "'";
  if (!dimensions_positive(s) || !s.T_link_shape.matrix().allFinite()) {
    return fail(CellError::UrdfStructure, at + " has a non-positive or non-finite size or origin");
  }
  const Scalar extent = std::max(
      {s.T_link_shape.translation().cwiseAbs().maxCoeff(), s.radius, s.length, s.size.maxCoeff()});
  if (!(extent <= kMaxCoordinateM)) {
    return fail(CellError::UrdfStructure, at + " size or origin above kMaxCoordinateM = " +
                                              std::to_string(kMaxCoordinateM) + " m");
  }
  return s;
}

// Tree joints and collision shapes, link by link in the link order.
Status<Err> build_links(const Source& src, const LinkOrder& links,
                        const std::map<std::string, int>& q_of, CellModel& cell) {
  cell.tree.link_count = links.order.size();
  cell.links.resize(links.order.size());
  for (std::size_t i = 0; i < links.order.size(); ++i) {
    const auto& l = links.order[i];
    cell.links[i].name = l->name;
    if (i > 0) {
      auto tj = tree_joint(src, links, i, q_of);
      if (!tj) return tj.error();
      if (!cell.tree.joints.push_back(tj.value())) {
        return fail(CellError::UrdfStructure, src.urdf_file.string() + ": too many joints");
      }
    }
    for (const auto& c : l->collision_array) {
      if (!c || !c->geometry) continue;
      auto s = collision_shape(src, l->name, *c);
      if (!s) return s.error();
      cell.links[i].collision.push_back(std::move(s).value());
    }
  }
  return {};
}

// Arm model: base = chain base link at q = 0, flange = child of J6, tool = chain tip.
void derive_arm(const LinkOrder& links, const ArmChain& chain, CellModel& cell) {
  kinematics::LinkPoses P;
  cell.tree.forward(JointArray{}, P);
  const int flange_i = lookup(links.index, chain.joints[5]->child_link_name);
  kinematics::ArmKinematics& arm = cell.arm;
  arm.T_world_base = P[static_cast<std::size_t>(lookup(links.index, chain.base))];
  arm.T_flange_tool = P[static_cast<std::size_t>(flange_i)].inverse() *
                      P[static_cast<std::size_t>(lookup(links.index, chain.tip))];
  std::array<Iso3, kArmJoints> T_base_joint;
  for (std::size_t k = 0; k < kArmJoints; ++k) {
    const int child = lookup(links.index, chain.joints[k]->child_link_name);
    const auto& tj = cell.tree.joints[static_cast<std::size_t>(child - 1)];
    T_base_joint[k] = arm.T_world_base.inverse() * P[static_cast<std::size_t>(tj.parent_link)] *
                      tj.T_parent_joint;
    arm.q_min[k] = tj.lower;
    arm.q_max[k] = tj.upper;
    arm.qd_max[k] = tj.velocity_limit;
  }
  arm.dh =
      identify_dh(T_base_joint, arm.T_world_base.inverse() * P[static_cast<std::size_t>(flange_i)]);
}

// Seed of the DH check's draws: fixed, so a cell loads (or fails, naming the same joints) alike
// every time.
constexpr std::uint64_t kDhTrialSeed = 1;

// The arm joints of trial `trial` of the DH check: q = 0 first, then seeded draws within the
// limits (+-180 deg where a limit is infinite), from Vigil's one generator.
ArmJoints dh_trial_joints(const kinematics::ArmKinematics& arm, int trial, SplitMix64& rng) {
  ArmJoints q{};
  for (std::size_t k = 0; k < kArmJoints; ++k) {
    const Scalar lo = std::isfinite(arm.q_min[k]) ? arm.q_min[k] : -kPi;
    const Scalar hi = std::isfinite(arm.q_max[k]) ? arm.q_max[k] : kPi;
    q[k] = trial == 0 ? 0.0 : lo + (hi - lo) * rng.uniform();
  }
  return q;
}

// The URDF chain and the DH model must agree (they are two descriptions of one arm).
Status<Err> check_dh_agrees(const Source& src, const LinkOrder& links, const ArmChain& chain,
                            const CellModel& cell) {
  const kinematics::ArmKinematics& arm = cell.arm;
  const auto flange_i =
      static_cast<std::size_t>(lookup(links.index, chain.joints[5]->child_link_name));
  SplitMix64 rng(kDhTrialSeed);
  for (int trial = 0; trial < 12; ++trial) {
    const ArmJoints q = dh_trial_joints(arm, trial, rng);
    JointArray qa{};
    std::copy(q.begin(), q.end(), qa.begin());
    kinematics::LinkPoses P;
    cell.tree.forward(qa, P);
    Scalar ep = 0, er = 0;
    kinematics::ArmKinematics::pose_error(P[flange_i], arm.flange_pose(q), ep, er);
    if (ep < 1e-9 && er < 1e-9) continue;
    std::string qs;
    for (std::size_t k = 0; k < kArmJoints; ++k) qs += (k ? ", " : "") + fmt("%.1f", rad2deg(q[k]));
    return fail(
        CellError::UrdfStructure,
        src.at_joint(chain.joints[0]->name) +
            ": arm chain is not a Viper-class DH chain: at q = (" + qs + ") deg the URDF flange '" +
            chain.joints[5]->child_link_name + "' differs from the DH model (" +
            fmt("a1 %.4f a2 %.4f a3 %.4f", arm.dh.a1, arm.dh.a2, arm.dh.a3) +
            fmt(" d1 %.4f d4 %.4f d6 %.4f", arm.dh.d1, arm.dh.d4, arm.dh.d6) + ") by " +
            fmt("%.3g m, %.3g rad", ep, er) + "; see docs/cell.md for the link frame convention");
  }
  return {};
}

// Tool link: the nearest link with collision geometry from the chain tip up to the flange (the
// flange itself when none has).
int tool_link_of(const CellModel& cell, int tip_i, int flange_i) {
  for (int l = tip_i; l >= 0;) {
    if (!cell.links[static_cast<std::size_t>(l)].collision.empty()) return l;
    if (l == flange_i || l == 0) break;
    l = cell.tree.joints[static_cast<std::size_t>(l - 1)].parent_link;
  }
  return flange_i;
}

// Rotary table: the joint named table_joint, else the first movable joint after the arm.
int table_q_index_of(const std::map<std::string, int>& q_of, std::size_t dof) {
  if (q_of.count("table_joint") != 0) return q_of.at("table_joint");
  return dof > kArmJoints ? static_cast<int>(kArmJoints) : -1;
}

// SRDF disable_collisions pairs, by link index.
Status<Err> resolve_disabled_pairs(const Source& src, const SrdfData& srdf, const LinkOrder& links,
                                   CellModel& cell) {
  for (const auto& d : srdf.disabled) {
    const auto a = links.index.find(d.a), b = links.index.find(d.b);
    if (a == links.index.end() || b == links.index.end()) {
      return fail(CellError::SrdfParse, where(src.srdf_file, d.line) +
                                            ": disable_collisions names unknown link '" +
                                            (a == links.index.end() ? d.a : d.b) + "'");
    }
    cell.disabled_pairs.emplace_back(a->second, b->second);
  }
  return {};
}

// SRDF group_state "home": movable joints only, each value within its joint's limits.
Status<Err> resolve_home(const Source& src, const SrdfData& srdf,
                         const std::map<std::string, int>& q_of, CellModel& cell) {
  cell.home = JointArray{};
  for (const auto& h : srdf.home) {
    const auto it = q_of.find(h.joint);
    if (it == q_of.end()) {
      return fail(CellError::SrdfParse, where(src.srdf_file, h.line) +
                                            ": group_state 'home' names unknown or fixed joint '" +
                                            h.joint + "'");
    }
    const kinematics::TreeJoint* tj = nullptr;
    for (const auto& j : cell.tree.joints) {
      if (j.q_index == it->second) tj = &j;
    }
    if (tj == nullptr || h.value < tj->lower || h.value > tj->upper) {
      return fail(CellError::SrdfParse, where(src.srdf_file, h.line) +
                                            ": group_state 'home' value of joint '" + h.joint +
                                            "' is outside its limits");
    }
    cell.home[static_cast<std::size_t>(it->second)] = h.value;
  }
  return {};
}

// The arm, tool link, table joint and SRDF names of a cell whose tree and shapes are built.
Status<Err> complete_cell(const Source& src, const SrdfData& srdf, const LinkOrder& links,
                          const ArmChain& chain, const std::map<std::string, int>& q_of,
                          CellModel& cell) {
  derive_arm(links, chain, cell);
  if (auto s = check_dh_agrees(src, links, chain, cell); !s) return s;
  cell.tool_link = tool_link_of(cell, lookup(links.index, chain.tip),
                                lookup(links.index, chain.joints[5]->child_link_name));
  cell.table_q_index = table_q_index_of(q_of, cell.tree.dof);
  if (auto s = resolve_disabled_pairs(src, srdf, links, cell); !s) return s;
  return resolve_home(src, srdf, q_of, cell);
}

}  // namespace

CellResult load_cell(const std::filesystem::path& urdf_in, const std::filesystem::path& srdf_in) {
  std::error_code ec;
  Source src;
  src.urdf_file = std::filesystem::absolute(urdf_in, ec);
  src.srdf_file = srdf_in.empty() ? srdf_in : std::filesystem::absolute(srdf_in, ec);
  auto xml = read_urdf_text(src);
  if (!xml) return xml.error();
  auto lines = preparse_urdf(src.urdf_file, xml.value());
  if (!lines) return lines.error();
  src.lines = std::move(lines).value();
  auto model = parse_urdfdom(src.urdf_file, xml.value());
  if (!model) return model.error();
  auto srdf = parse_srdf(src.srdf_file);
  if (!srdf) return srdf.error();

  CellModel cell;
  cell.name = model.value()->getName();
  cell.urdf_file = src.urdf_file;
  cell.srdf_file = src.srdf_file;
  auto links = link_order(src.urdf_file, *model.value());
  if (!links) return links.error();
  auto chain = arm_chain(src, srdf.value(), links.value());
  if (!chain) return chain.error();
  auto q_of = joint_q_indices(src, chain.value(), links.value());
  if (!q_of) return q_of.error();
  cell.tree.dof = q_of.value().size();
  cell.joint_names.assign(cell.tree.dof, "");
  for (const auto& [n, q] : q_of.value()) cell.joint_names[static_cast<std::size_t>(q)] = n;
  if (auto s = build_links(src, links.value(), q_of.value(), cell); !s) return s.error();
  if (auto s = complete_cell(src, srdf.value(), links.value(), chain.value(), q_of.value(), cell);
      !s) {
    return s.error();
  }
  return cell;
}

}  // namespace vigil::cell
