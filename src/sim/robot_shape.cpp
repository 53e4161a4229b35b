#include "coop_mapping/sim/robot_shape.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "coop_mapping/common/robot_model.h"
#include "coop_mapping/common/urdf_util.h"

namespace coop_mapping {
namespace sim {

namespace {

Material materialFor(const std::string& name) {
  if (name == "beacon") return Material::BEACON;
  if (name == "cube_axle") return Material::CUBE_AXLE;
  if (name == "cube_head") return Material::CUBE_HEAD;
  if (name == "black") return Material::ROBOT_DARK;
  return Material::ROBOT_BODY;
}
}  // namespace

std::optional<RobotShape> RobotShape::fromUrdf(const std::string& xml, std::string* error) {
  const auto model = RobotModel::fromXml(xml, error);
  if (!model) return std::nullopt;
  const urdf::ModelInterfaceSharedPtr urdf_model = parseUrdfXml(xml, error);
  if (!urdf_model) return std::nullopt;
  RobotShape shape;
  shape.name = model->name();
  for (const auto& kv : urdf_model->links_) {
    const auto& link = kv.second;
    const auto mount = model->mount(link->name);
    if (!mount) continue;
    if (link->name == model->rootLink() && link->collision && link->collision->geometry &&
        link->collision->geometry->type == urdf::Geometry::CYLINDER) {
      const auto* c = static_cast<const urdf::Cylinder*>(link->collision->geometry.get());
      shape.collision_radius = c->radius;
      const Eigen::Isometry3d t = *mount * urdfPoseToEigen(link->collision->origin);
      shape.collision_offset = t.translation().head<2>();
    }
    for (const auto& vis : link->visual_array) {
      if (!vis || !vis->geometry) continue;
      const Eigen::Isometry3d t = *mount * urdfPoseToEigen(vis->origin);
      Primitive p;
      p.centre = t.translation().head<2>();
      const Eigen::Vector3d xa = t.linear().col(0);
      p.yaw = std::atan2(xa.y(), xa.x());
      const double zc = t.translation().z();
      const bool vertical = std::abs(t.linear()(2, 2)) > 0.99;  // local z stays up
      if (vis->geometry->type == urdf::Geometry::BOX) {
        const auto* b = static_cast<const urdf::Box*>(vis->geometry.get());
        p.kind = Primitive::BOX;
        // Rotated boxes: use the world-axis extents of the rotated box.
        const Eigen::Vector3d e(0.5 * b->dim.x, 0.5 * b->dim.y, 0.5 * b->dim.z);
        const Eigen::Vector3d ext = t.linear().cwiseAbs() * e;
        if (vertical) {
          p.half_x = e.x();
          p.half_y = e.y();
        } else {
          p.yaw = 0.0;
          p.half_x = ext.x();
          p.half_y = ext.y();
        }
        p.z0 = zc - ext.z();
        p.z1 = zc + ext.z();
      } else if (vis->geometry->type == urdf::Geometry::CYLINDER) {
        const auto* c = static_cast<const urdf::Cylinder*>(vis->geometry.get());
        if (vertical) {
          p.kind = Primitive::CYLINDER;
          p.radius = c->radius;
          p.z0 = zc - 0.5 * c->length;
          p.z1 = zc + 0.5 * c->length;
        } else {
          // A horizontal cylinder (wheel): its bounding box.
          const Eigen::Vector3d e(c->radius, c->radius, 0.5 * c->length);
          const Eigen::Vector3d ext = t.linear().cwiseAbs() * e;
          p.kind = Primitive::BOX;
          p.yaw = 0.0;
          p.half_x = ext.x();
          p.half_y = ext.y();
          p.z0 = zc - ext.z();
          p.z1 = zc + ext.z();
        }
      } else {
        continue;  // meshes and spheres: not used by the Odete2 models
      }
      std::string mat_name = vis->material_name;
      if (mat_name.empty() && vis->material) mat_name = vis->material->name;
      p.material = materialFor(mat_name);
      urdf::Color col;
      col.r = col.g = col.b = 0.6f;
      if (vis->material) {
        col = vis->material->color;
      } else {
        const auto m = urdf_model->getMaterial(mat_name);
        if (m) col = m->color;
      }
      p.colour = Rgb{static_cast<uint8_t>(std::lround(255 * std::clamp(col.r, 0.f, 1.f))),
                     static_cast<uint8_t>(std::lround(255 * std::clamp(col.g, 0.f, 1.f))),
                     static_cast<uint8_t>(std::lround(255 * std::clamp(col.b, 0.f, 1.f)))};
      shape.parts.push_back(p);
    }
  }
  return shape;
}

std::optional<RobotShape> RobotShape::fromUrdfFile(const std::string& path, std::string* error) {
  std::ifstream f(path);
  if (!f) {
    if (error) *error = path + ": cannot open URDF";
    return std::nullopt;
  }
  std::stringstream ss;
  ss << f.rdbuf();
  std::string err;
  auto s = fromUrdf(ss.str(), &err);
  if (!s && error) *error = path + ": " + err;
  return s;
}

void RobotShape::appendPlaced(const Pose2& pose, int robot_id, std::vector<Primitive>* out) const {
  const double c = std::cos(pose.theta), s = std::sin(pose.theta);
  for (Primitive p : parts) {
    p.centre = Eigen::Vector2d(pose.x + c * p.centre.x() - s * p.centre.y(),
                               pose.y + s * p.centre.x() + c * p.centre.y());
    p.yaw = wrapAngle(p.yaw + pose.theta);
    p.robot_id = robot_id;
    out->push_back(p);
  }
}

std::vector<Primitive> RobotShape::placed(const Pose2& pose, int robot_id) const {
  std::vector<Primitive> out;
  appendPlaced(pose, robot_id, &out);
  return out;
}

Eigen::Vector2d RobotShape::collisionCentre(const Pose2& pose) const {
  const double c = std::cos(pose.theta), s = std::sin(pose.theta);
  return Eigen::Vector2d(pose.x + c * collision_offset.x() - s * collision_offset.y(),
                         pose.y + s * collision_offset.x() + c * collision_offset.y());
}

}  // namespace sim
}  // namespace coop_mapping
