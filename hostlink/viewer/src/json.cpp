// JSON for the page: state, diagnostics, cell, witness points.
#include "vigil/viewer/json.hpp"
#include "vigil/cell/scene_from_cell.hpp"

#include <cmath>
#include <cstring>

namespace vigil::viewer {
namespace {

nlohmann::json joints(const JointArray& q, std::size_t dof) {
  nlohmann::json a = nlohmann::json::array();
  for (std::size_t j = 0; j < dof && j < q.size(); ++j) a.push_back(q[j]);
  return a;
}
/// Column-major 4x4 (three.js Matrix4.fromArray).
nlohmann::json matrix(const Iso3& T) {
  nlohmann::json a = nlohmann::json::array();
  const Eigen::Matrix4d& m = T.matrix();
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) a.push_back(m(r, c));
  return a;
}
nlohmann::json vec(const Vec3& v) { return nlohmann::json::array({v.x(), v.y(), v.z()}); }
double ms(std::int64_t ns) { return static_cast<double>(ns) / 1e6; }
const char* kind_name(cell::ShapeKind k) {
  switch (k) {
    case cell::ShapeKind::Sphere:
      return "sphere";
    case cell::ShapeKind::Box:
      return "box";
    case cell::ShapeKind::Cylinder:
      return "cylinder";
    case cell::ShapeKind::Mesh:
      return "mesh";
  }
  return "?";
}
nlohmann::json pair_json(const wire::DiagPair& p) {
  if (p.index < 0) return nullptr;
  return {{"index", p.index},
          {"name", std::string(p.name.data(), strnlen(p.name.data(), p.name.size()))},
          {"now_mm", mm_or_null(p.now_m)},
          {"predicted_mm", mm_or_null(p.predicted_m)},
          {"d_low_mm", mm_or_null(p.d_low_m)},
          {"d_high_mm", mm_or_null(p.d_high_m)}};
}
const char* cause_name(std::uint8_t c) {
  static const char* const names[] = {
      "none",         "predicted_violation", "unproven_within_budget",
      "query_failed", "link_fault",          "frozen_controller"};
  return c <= wire::kDiagCauseMax ? names[c] : "invalid";
}

}  // namespace

nlohmann::json mm_or_null(double m) {
  return std::isfinite(m) ? nlohmann::json(1e3 * m) : nlohmann::json(nullptr);
}

nlohmann::json state_json(const wire::RobotState& s) {
  return {{"seq", s.seq},
          {"cycle", s.cycle},
          {"mode", wire::to_string(s.mode)},
          {"dof", s.dof},
          {"q_rad", joints(s.q_meas_rad, s.dof)},
          {"q_cmd_rad", joints(s.q_cmd_rad, s.dof)},
          {"tool_m", nlohmann::json::array({s.tool_p_m[0], s.tool_p_m[1], s.tool_p_m[2]})},
          {"estop_latched", s.estop_latched},
          {"stop_reason", wire::to_string(s.stop_reason)},
          {"moving", s.moving},
          {"monitor_speed_cmd_pct", s.monitor_speed_cmd_pct},
          {"monitor_speed_eff_pct", s.monitor_speed_eff_pct},
          {"heartbeat_scale", s.heartbeat_scale},
          {"heartbeat_age_ms", ms(s.heartbeat_age_ns)},
          {"supervision", wire::to_string(s.supervision)},
          {"echo_heartbeat_seq", s.echo_heartbeat_seq},
          {"echo_hold_ms", ms(s.echo_hold_ns)},
          {"beep_level", s.beep_level},
          {"message_code", s.message_code},
          {"instructions_done", s.instructions_done},
          {"program_idle", s.program_idle}};
}

nlohmann::json diag_json(const wire::Diagnostics& d) {
  nlohmann::json path = nlohmann::json::array();
  for (std::size_t i = 0; i < d.path_count && i < d.path_tool_m.size(); ++i) {
    path.push_back({d.path_tool_m[i][0], d.path_tool_m[i][1], d.path_tool_m[i][2]});
  }
  return {{"state_seq", d.state_seq},
          {"mode", wire::to_string(d.mode)},
          {"path_tool_m", path},
          {"horizon_s",
           std::isfinite(d.horizon_s) ? nlohmann::json(d.horizon_s) : nlohmann::json(nullptr)},
          {"queries", d.queries},
          {"worst", pair_json(d.worst)},
          {"closest", pair_json(d.closest)},
          {"decision", wire::to_string(d.decision)},
          {"beep_level", d.beep_level},
          {"set_speed", d.set_speed},
          {"speed_target_pct", d.speed_target_pct},
          {"cause", cause_name(d.cause)},
          {"query_ok", d.query_ok}};
}

nlohmann::json cell_json(const cell::CellModel& cell,
                         std::map<std::string, std::filesystem::path>& mesh_files,
                         const std::string& url_prefix) {
  nlohmann::json links = nlohmann::json::array();
  for (std::size_t i = 0; i < cell.links.size(); ++i) {
    nlohmann::json shapes = nlohmann::json::array();
    for (const cell::ShapeSpec& s : cell.links[i].collision) {
      nlohmann::json j = {
          {"kind", kind_name(s.kind)}, {"name", s.name}, {"T", matrix(s.T_link_shape)}};
      switch (s.kind) {
        case cell::ShapeKind::Sphere:
          j["radius"] = s.radius;
          break;
        case cell::ShapeKind::Box:
          j["size"] = vec(s.size);
          break;
        case cell::ShapeKind::Cylinder:
          j["radius"] = s.radius;
          j["length"] = s.length;
          break;
        case cell::ShapeKind::Mesh: {
          const std::string ext = s.mesh_file.extension().string();
          const std::string url = url_prefix + std::to_string(mesh_files.size()) + ext;
          mesh_files[url] = s.mesh_file;
          j["url"] = url;
          j["format"] = ext.size() > 1 ? ext.substr(1) : "";
          j["scale"] = vec(s.mesh_scale);
          break;
        }
      }
      shapes.push_back(j);
    }
    links.push_back({{"index", i}, {"name", cell.links[i].name}, {"shapes", shapes}});
  }
  nlohmann::json joints_j = nlohmann::json::array();
  for (const kinematics::TreeJoint& j : cell.tree.joints) {
    const char* type = j.type == kinematics::JointType::Revolute    ? "revolute"
                       : j.type == kinematics::JointType::Prismatic ? "prismatic"
                                                                    : "fixed";
    joints_j.push_back({{"type", type},
                        {"parent", j.parent_link},
                        {"child", j.child_link},
                        {"q_index", j.q_index},
                        {"origin", matrix(j.T_parent_joint)},
                        {"axis", vec(j.axis)}});
  }
  return {{"name", cell.name},
          {"links", links},
          {"joints", joints_j},
          {"joint_names", cell.joint_names},
          {"dof", cell.tree.dof},
          {"tool_link", cell.tool_link},
          {"table_q_index", cell.table_q_index},
          {"home_rad", joints(cell.home, cell.tree.dof)}};
}

Witness::Witness(const cell::CellModel& cell) {
  auto scene = cell::scene_from_cell(cell);
  if (!scene) {
    error_ = scene.error().message;
    return;
  }
  scene_ = std::make_unique<geometry::Scene>(std::move(scene.value()));
  for (std::size_t p = 0; p < scene_->pair_count(); ++p)
    names_.push_back(scene_->pair_name(static_cast<int>(p)));
}

nlohmann::json Witness::at(const JointArray& q) {
  if (!scene_ || scene_->pair_count() == 0) return nullptr;
  geometry::ClearanceRequest req;
  scene_->clearance(q, req, result_);
  if (result_.closest_pair < 0 || static_cast<std::size_t>(result_.closest_pair) >= names_.size())
    return nullptr;
  return {{"pair", names_[static_cast<std::size_t>(result_.closest_pair)]},
          {"clearance_mm", mm_or_null(result_.min_distance)},
          {"a", vec(result_.point_a)},
          {"b", vec(result_.point_b)}};
}

}  // namespace vigil::viewer
