// Description of a robot cell (URDF + SRDF): links, joints, collision shapes, arm.
#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "vigil/core/result.hpp"
#include "vigil/core/types.hpp"
#include "vigil/kinematics/arm.hpp"
#include "vigil/kinematics/tree.hpp"

namespace vigil::cell {

/// The URDF geometry elements the loader reads (<sphere>, <box>, <cylinder>, <mesh>).
enum class ShapeKind : std::uint8_t { Sphere, Box, Cylinder, Mesh };

/// One collision element of a link, in the link frame. Cylinders are along their local z axis
/// and centred at the origin (URDF convention).
struct ShapeSpec {
  ShapeKind kind = ShapeKind::Sphere;
  Iso3 T_link_shape = Iso3::Identity();
  Scalar radius = 0.0;       ///< sphere, cylinder radius; m
  Scalar length = 0.0;       ///< cylinder height; m
  Vec3 size = Vec3::Zero();  ///< box full extents; m
  Vec3 mesh_scale = Vec3::Ones();
  std::filesystem::path mesh_file;  ///< absolute path for meshes
  std::string name;                 ///< collision element name from URDF (may be empty)
};

struct LinkSpec {
  std::string name;
  std::vector<ShapeSpec> collision;
};

struct JointSpec {
  std::string name;
  std::string parent, child;
};

/// Loaded cell. Link indices follow kinematics::Tree numbering.
struct CellModel {
  std::string name;
  std::filesystem::path urdf_file, srdf_file;
  kinematics::Tree tree;
  std::vector<LinkSpec> links;                      ///< indexed by tree link index
  std::vector<std::string> joint_names;             ///< indexed by q index (arm J1..J6, then table)
  kinematics::ArmKinematics arm;                    ///< derived from the URDF arm chain
  int table_q_index = -1;                           ///< q index of the rotary table joint
  int tool_link = -1;                               ///< link carrying the tool (probe)
  std::vector<std::pair<int, int>> disabled_pairs;  ///< SRDF disable_collisions, link indices
  JointArray home{};  ///< SRDF group_state "home" if present, else zeros

  [[nodiscard]] int link_index(const std::string& name) const noexcept;  ///< -1 when absent
  [[nodiscard]] bool adjacent(int link_a, int link_b) const noexcept;    ///< parent/child
  [[nodiscard]] bool collision_disabled(int link_a, int link_b) const noexcept;
};

enum class CellError : std::uint8_t {
  FileNotFound,
  UrdfParse,      ///< urdfdom rejected the file
  UrdfStructure,  ///< unsupported joint type, too many links, missing arm chain, ...
  SrdfParse,
  MeshNotFound,
};
const char* to_string(CellError e) noexcept;

/// Loads a cell from a folder holding cell.urdf (and optionally cell.srdf), or from explicit
/// files. Errors name the file and, where known, the line or element.
Result<CellModel, Error<CellError>> load_cell(const std::filesystem::path& dir);
Result<CellModel, Error<CellError>> load_cell(const std::filesystem::path& urdf,
                                              const std::filesystem::path& srdf);

/// Folder of the reference cell: $VIGIL_CELL_DIR, else <data folder>/cell/reference
/// (vigil/core/data_dir.hpp: <executable>/../share/vigil or $VIGIL_DATA_DIR). Unchecked:
/// load_cell says when it, or the data folder, is missing.
std::filesystem::path reference_cell_dir();

}  // namespace vigil::cell
