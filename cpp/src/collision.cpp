// The collision model: the segments, the default shapes (FCL primitives sized by
// collision_sizing.cpp) and meshes, and the model's copies, which share those shapes.
#include "kinfilter/collision.hpp"

#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/geometry/shape/sphere.h>

#include <algorithm>
#include <stdexcept>

#include "collision_internal.hpp"

namespace kinfilter {
namespace {

using Mesh = fcl::BVHModel<fcl::OBBRSSd>;

// A default shape's local box about its origin, as FCL's computeLocalAABB makes it: set here,
// since the call into FCL costs several times the arithmetic, and while the learner learns both
// models take new sizes every frame.
void set_local_box(Geometry& g, const Vec3& half, double radius) {
  g.aabb_local.max_ = half;
  g.aabb_local.min_ = -half;
  g.aabb_center.setZero();
  g.aabb_radius = radius;
}

// The sizes of the default shapes, as their constructors take them, and their local boxes.
void set_size(fcl::Sphered& sphere, double radius) {
  sphere.radius = radius;
  set_local_box(sphere, Vec3::Constant(radius), radius);
}
void set_size(fcl::Capsuled& capsule, double radius, double length) {
  capsule.radius = radius;
  capsule.lz = length;
  const Vec3 half(radius, radius, 0.5 * length + radius);
  set_local_box(capsule, half, half.norm());
}
void set_size(fcl::Boxd& box, double x, double y, double z) { set_box_size(box, Vec3(x, y, z)); }

template <typename Shape, typename... Args>
GeometryPtr make_geometry(Args... args) {
  auto g = std::make_shared<Shape>(args...);
  set_size(*g, args...);
  return g;
}

// A default shape at a new size: in place when no other model or scene holds it (while the
// learner learns, the lengths move every frame, and the smoother sets its keyframe's for its
// pass), else a new one, so that no copy sees its shapes change.
template <typename Shape, typename... Args>
void reshape(GeometryPtr& g, Args... args) {
  if (g.use_count() != 1) {
    g = make_geometry<Shape>(args...);
    return;
  }
  // Made non-const by make_geometry, and held by this pointer alone.
  set_size(const_cast<Shape&>(static_cast<const Shape&>(*g)), args...);
}

}  // namespace

void set_box_size(fcl::Boxd& box, const Vec3& side) {
  box.side = side;
  const Vec3 half = 0.5 * side;
  set_local_box(box, half, half.norm());
}

const std::array<std::string, kSegmentCount>& segment_names() {
  static const std::array<std::string, kSegmentCount> names{
      "head",       "torso",         "pelvis",        "upper_arm_left", "forearm_left",
      "hand_left",  "upper_arm_right", "forearm_right", "hand_right",     "thigh_left",
      "shank_left", "thigh_right",   "shank_right"};
  return names;
}

Segment segment_from_name(const std::string& name) {
  const auto& names = segment_names();
  const auto it = std::find(names.begin(), names.end(), name);
  if (it == names.end()) {
    std::string known;
    for (const auto& n : names) known += (known.empty() ? "" : ", ") + n;
    throw std::out_of_range("segment: unknown segment '" + name + "', expected one of: " + known);
  }
  return static_cast<Segment>(it - names.begin());
}

Segment limb_segment(Limb limb, int index) {
  const int l = index_of(limb);
  if (l < 0 || l >= kLimbCount || index < 0 || index > 2 || kLimbSegments[l][index] < 0) {
    throw std::out_of_range("limb_segment: no segment " + std::to_string(index) + " in limb " +
                            std::to_string(l));
  }
  return static_cast<Segment>(kLimbSegments[l][index]);
}

void SelfCollision::Impl::resize(const std::array<double, kBoneCount>& lengths) {
  size_shapes(lengths);
  for (int l = 0; l < kLimbCount; ++l) reshape<fcl::Sphered>(root_ball[l], radius[kLimbSegments[l][0]]);
  reshape<fcl::Sphered>(primitive[kHead], radius[kHead]);
  reshape<fcl::Boxd>(primitive[kPelvis], 2.0 * trunk_half_width, 2.0 * radius[kPelvis], 2.0 * pelvis_half_height);
  for (int seg = 3; seg < kSegmentCount; ++seg) reshape<fcl::Capsuled>(primitive[seg], radius[seg], length[seg]);
}

SelfCollision::SelfCollision(const SkeletonProfile& profile, const BodyModel& model,
                             const CollisionConfig& config)
    : impl_(std::make_shared<Impl>()) {
  config.validate();
  model.validate();
  Impl& m = *impl_;
  m.profile = profile;
  m.radius_scale = config.radius_scale;
  m.clearance_m = config.clearance_m;
  m.choose_pairs(config);
  m.resize(model.bone_lengths_m);
}

SelfCollision::SelfCollision(const SelfCollision&) = default;
SelfCollision& SelfCollision::operator=(const SelfCollision&) = default;
SelfCollision::SelfCollision(SelfCollision&&) noexcept = default;
SelfCollision& SelfCollision::operator=(SelfCollision&&) noexcept = default;
SelfCollision::~SelfCollision() = default;

void SelfCollision::detach() {
  if (impl_.use_count() > 1) impl_ = std::make_shared<Impl>(*impl_);
}

void SelfCollision::set_bone_lengths(const std::array<double, kBoneCount>& bone_lengths_m) {
  if (bone_lengths_m == impl_->bone_lengths_m) return;
  BodyModel::check_bone_lengths(bone_lengths_m);
  detach();
  impl_->resize(bone_lengths_m);
}

void SelfCollision::set_segment_mesh(Segment segment,
                                     const Eigen::Ref<const PositionsMatrix>& vertices_m,
                                     const Eigen::Ref<const TrianglesMatrix>& triangles) {
  const long v = vertices_m.rows();
  if (v < 3) {
    throw std::invalid_argument("vertices_m: expected at least 3 vertices, got " + std::to_string(v));
  }
  if (!vertices_m.allFinite()) throw std::invalid_argument("vertices_m: expected finite coordinates");
  if (triangles.rows() < 1) throw std::invalid_argument("triangles: expected at least 1 triangle, got 0");
  if (triangles.minCoeff() < 0 || triangles.maxCoeff() >= v) {
    throw std::invalid_argument("triangles: expected vertex indices in [0, " + std::to_string(v - 1) +
                                "], got [" + std::to_string(triangles.minCoeff()) + ", " +
                                std::to_string(triangles.maxCoeff()) + "]");
  }
  std::vector<fcl::Vector3d> points(v);
  for (long i = 0; i < v; ++i) points[i] = vertices_m.row(i).transpose();
  std::vector<fcl::Triangle> faces(triangles.rows());
  for (long i = 0; i < triangles.rows(); ++i) {
    faces[i] = fcl::Triangle(triangles(i, 0), triangles(i, 1), triangles(i, 2));
  }
  auto mesh = std::make_shared<Mesh>();
  mesh->beginModel(static_cast<int>(faces.size()), static_cast<int>(points.size()));
  mesh->addSubModel(points, faces);
  mesh->endModel();
  mesh->computeLocalAABB();
  detach();
  impl_->mesh[static_cast<int>(segment)] = std::move(mesh);
}

void SelfCollision::clear_segment_mesh(Segment segment) {
  detach();
  impl_->mesh[static_cast<int>(segment)].reset();
}

const SkeletonProfile& SelfCollision::profile() const { return impl_->profile; }

}  // namespace kinfilter
