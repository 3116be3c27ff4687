// Table-top scenes for the arm's trials: several objects (the 17 UMD categories of sim/tool_model.h and the
// unseen objects of sim/unseen_models.h) and task props (sim/props.h), each resting stably on a table at a
// random position and yaw where no two footprints overlap (sim/placement.h), seen by the arm's eye-to-hand
// camera as colour and depth, with the exact ground truth: per-pixel affordance labels and instances, every
// object's pose and parts (sim/affordance_truth.h gives the affordance of a 3D point), the props' targets.
//
// The world frame is sim/scene.h's: z up, the table top at z = 0, metres, the table centred on the origin. The
// camera frame is OpenCV's. A scene is a function of its spec and seed: the same pair gives the same bytes.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "sim/props.h"
#include "sim/scene.h"

namespace affctx::sim {

// One requested object or prop: its name and, optionally, its fixed pose (x, y in m, yaw in rad) on the table.
struct TabletopItem {
  std::string name;
  std::optional<Vec3> pose;
};

// The arm's camera, across the table from the arm (on +x at azimuth 0) looking down at `look_at`. With the arm's
// base at world (-0.5, 0, 0), elevation 50 and distance 0.75 are arm::default_base_from_camera(); the default
// here is steeper, near top-down like the paper's Kinect over the table.
struct TabletopCamera {
  CameraIntrinsics intrinsics;  // Kinect v1 at 640x480
  double elevation_deg = 70;    // the line of sight's angle below the horizontal (90: straight down)
  double azimuth_deg = 0;       // the direction from look_at to the camera, about z from +x
  double distance_m = 1.0;      // eye to look_at
  double roll_deg = 0;          // about the line of sight
  Vec3 look_at = Vec3::Zero();
  std::optional<Pose> world_from_camera;  // when set, replaces the five above

  // world_from_camera, or the look-at pose above (image y as close to -z as the view allows).
  Pose pose() const;
};

struct TabletopSpec {
  std::vector<TabletopItem> objects;  // UMD category or unseen object names
  int random_objects = 0;             // more objects, drawn from the seed without repeats while the list lasts,
  bool random_unseen = false;         // from the unseen objects (true) or the UMD categories (false)
  std::vector<TabletopItem> props;    // "peg", "string", "beans"
  Vec2 table_half_size{0.30, 0.40};   // objects rest within |x| <= .x(), |y| <= .y()
  double margin_m = 0.02;             // the least gap between two footprints, and to that area's edge
  TabletopCamera camera;
  bool depth_noise = true;            // false: exact depth (camera z rounded to whole mm), no holes
  bool textures = true;               // false: flat colours
  bool random_lighting = true;        // false: a fixed lamp above the camera
};

struct TabletopObject {
  std::string name;      // "knife_1": the category and its count in the scene
  std::string category;  // a UMD category or an unseen object's name
  bool unseen = false;
  ToolModel model;       // tool frame: resting on z = 0
  Pose world_from_object = Pose::Identity();
  int instance = 0;      // its value in the instance map: 1 + its index in objects
};

struct TabletopProp {
  std::string name;  // "peg_1"
  PropModel prop;    // kind, model, target (prop frame), task affordance
  Pose world_from_prop = Pose::Identity();
  Vec3 target_world = Vec3::Zero();
  int instance = 0;  // objects.size() + 1 + its index in props
};

struct TabletopScene {
  uint64_t seed = 0;
  CameraIntrinsics intrinsics;
  Pose world_from_camera = Pose::Identity();
  Vec2 table_half_size = Vec2::Zero();
  std::vector<TabletopObject> objects;
  std::vector<TabletopProp> props;
  std::vector<Solid> solids;  // table, floor, wall (what the renderer needs; not in the ground truth JSON)
  Capture capture;
};

// The scene of `spec` for `seed`. Throws std::invalid_argument naming an unknown object or prop, and
// std::runtime_error naming the object that does not fit on the table (or the fixed poses that collide).
TabletopScene make_tabletop(const TabletopSpec& spec, uint64_t seed);

struct TabletopFrame {
  cv::Mat bgr;       // CV_8UC3
  cv::Mat depth;     // CV_16U, camera z in mm, 0 = missing
  cv::Mat label;     // CV_8U, affordance id 0..7 (0: background, props)
  cv::Mat instance;  // CV_8U, 0: table and background, else the object's or prop's instance
};

// Renders the scene (sim/render.h's ray caster, noise seeded from scene.seed). One thread.
TabletopFrame render_tabletop(const TabletopScene& scene);

// Whether `name` is one of the 17 UMD categories or an unseen object.
bool is_tabletop_object(const std::string& name);

}  // namespace affctx::sim
