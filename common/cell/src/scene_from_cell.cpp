// Scene construction from a cell: bodies from the collision elements, pairs by MoveIt's rules.
#include "vigil/cell/scene_from_cell.hpp"

#include <algorithm>
#include <string>
#include <vector>

namespace vigil::cell {

namespace {

using geometry::ConvexShape;
using geometry::Scene;
using GE = geometry::GeometryResultError;
using geometry::GeometryError;

Result<ConvexShape, GE> make_shape(const ShapeSpec& s, Scalar margin) {
  switch (s.kind) {
    case ShapeKind::Sphere:
      return ConvexShape::sphere(s.radius, margin);
    case ShapeKind::Box:
      return ConvexShape::box(s.size, margin);
    case ShapeKind::Cylinder:
      return ConvexShape::cylinder(s.radius, s.length, margin);
    case ShapeKind::Mesh:
      return ConvexShape::from_mesh_file(s.mesh_file, s.mesh_scale, margin);
  }
  return GE{GeometryError::InvalidShape, "unknown shape kind"};
}

/// Parent link of each link (-1: none) and the root of its rigid group: fixed joints are
/// followed towards the root, bodies of one group never move relative to each other, group 0 is
/// the world.
struct LinkGroups {
  std::vector<int> parent, root;
};

LinkGroups link_groups(const CellModel& cell, std::size_t links) {
  LinkGroups g{std::vector<int>(links, -1), std::vector<int>(links, 0)};
  std::vector<bool> fixed_joint(links, true);
  for (const auto& j : cell.tree.joints) {
    if (j.child_link < 0 || static_cast<std::size_t>(j.child_link) >= links) continue;
    g.parent[static_cast<std::size_t>(j.child_link)] = j.parent_link;
    fixed_joint[static_cast<std::size_t>(j.child_link)] = j.type == kinematics::JointType::Fixed;
  }
  for (std::size_t i = 0; i < links; ++i) {
    int l = static_cast<int>(i);
    for (std::size_t guard = 0; guard <= links && l > 0; ++guard) {
      if (!fixed_joint[static_cast<std::size_t>(l)] || g.parent[static_cast<std::size_t>(l)] < 0)
        break;
      l = g.parent[static_cast<std::size_t>(l)];
    }
    g.root[i] = std::max(l, 0);
  }
  return g;
}

Status<GE> add_bodies(Scene& scene, const CellModel& cell, const LinkGroups& g) {
  for (std::size_t li = 0; li < cell.links.size(); ++li) {
    const auto& link = cell.links[li];
    for (std::size_t k = 0; k < link.collision.size(); ++k) {
      const auto& spec = link.collision[k];
      const std::string name =
          link.name + "/" + (spec.name.empty() ? std::to_string(k) : spec.name);
      auto shape = make_shape(spec, scene.options().margin);
      if (!shape) return GE{shape.error().code, "link '" + name + "': " + shape.error().message};
      if (!shape->valid()) {
        return GE{GeometryError::InvalidShape, "link '" + name + "': invalid " +
                                                   std::string(to_string(shape->kind())) +
                                                   " dimensions"};
      }
      auto b = scene.add_body(name, static_cast<int>(li), std::move(*shape), spec.T_link_shape,
                              g.root[li] != 0);
      if (!b) return b.error();
    }
  }
  return {};
}

Status<GE> add_pairs(Scene& scene, const CellModel& cell, const LinkGroups& g) {
  const auto& bodies = scene.bodies();
  for (std::size_t i = 0; i < bodies.size(); ++i) {
    for (std::size_t j = i + 1; j < bodies.size(); ++j) {
      const int la = bodies[i].link, lb = bodies[j].link;
      if (g.root[static_cast<std::size_t>(la)] == g.root[static_cast<std::size_t>(lb)]) continue;
      // Parent/child links (MoveIt's "Adjacent") and the SRDF list, from the model's data.
      const bool adjacent = g.parent[static_cast<std::size_t>(la)] == lb ||
                            g.parent[static_cast<std::size_t>(lb)] == la;
      if (adjacent) continue;
      const bool disabled =
          std::any_of(cell.disabled_pairs.begin(), cell.disabled_pairs.end(), [&](const auto& d) {
            return (d.first == la && d.second == lb) || (d.first == lb && d.second == la);
          });
      if (disabled) continue;
      auto p = scene.add_pair(static_cast<int>(i), static_cast<int>(j));
      if (!p) return p.error();
    }
  }
  return {};
}

}  // namespace

Result<Scene, GE> scene_from_cell(const CellModel& cell, const geometry::SceneOptions& options) {
  const std::size_t links = std::max(cell.links.size(), cell.tree.link_count);
  if (links > kMaxLinks) {
    return GE{GeometryError::BadLink,
              "cell has " + std::to_string(links) + " links, limit " + std::to_string(kMaxLinks)};
  }
  Scene scene(options);
  scene.set_tree(cell.tree);
  std::vector<std::string> names(links);
  for (std::size_t i = 0; i < cell.links.size(); ++i) names[i] = cell.links[i].name;
  scene.set_link_names(std::move(names));
  const LinkGroups groups = link_groups(cell, links);
  if (auto r = add_bodies(scene, cell, groups); !r) return r.error();
  if (auto r = add_pairs(scene, cell, groups); !r) return r.error();
  return scene;
}

}  // namespace vigil::cell
