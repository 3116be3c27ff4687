// A UMD-like capture set-up: one tool resting on a turntable (a box with fiducial markers at its top's corners,
// a plate, or the bare table), the support on a round or rectangular table, a floor, a wall behind the table and
// a few distractor objects; a Kinect-like camera looking down at the tool obliquely; a lamp and ambient light.
// The world frame: z up, the table top at z = 0, metres. The camera frame is OpenCV's (x right, y down, z
// forward), and pixel (u, v) (integer column and row) looks along ((u - cx) / fx, (v - cy) / fy, 1).
//
// A Scene holds what stays fixed over one tool's frames (the camera stays, as in UMD); frame k turns the
// turntable, and with it the tool, by turn * (k - 1) / frames.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/camera_intrinsics.h"
#include "core/random.h"
#include "sim/tool_model.h"

namespace affctx::sim {

struct Range {
  double lo = 0, hi = 0;
  double draw(Rng& rng) const { return lo == hi ? lo : rng.uniform(lo, hi); }
};

// What `affctx synth` randomises, with its defaults (docs/design/synthetic_world.md). Every range is drawn
// uniformly, per tool (the scene) unless it says per frame.
struct SceneOptions {
  CameraIntrinsics intrinsics;
  Range elevation_deg{35, 65};   // the camera's angle above the table plane (UMD: about 45)
  Range distance_m{0.55, 0.95};  // camera to the tool (UMD: under a metre)
  Range roll_deg{-4, 4};
  double look_jitter_m = 0.04;   // the point looked at, off the tool's centre
  // Support: a turntable box, a turntable plate or the bare table, with these probabilities (the rest: table).
  double p_box = 0.6, p_plate = 0.2;
  Range distractors{0, 4};       // objects on the table and the floor (whole numbers)
  bool textures = true;          // wood, noise and marker textures; false: flat colours
  bool random_lighting = true;   // false: a fixed lamp above the camera, fixed ambient light and exposure
  bool depth_noise = true;       // false: exact depth (rounded to whole mm), no holes
  Range turn_deg{200, 360};      // how far the turntable turns over all frames of a tool
};

// An analytic solid of the set-up (not part of a tool): its top faces (local normal +z) may have their own
// material (a table top, the turntable's marker face).
struct Solid {
  enum class Kind { kPlane, kBox, kCylinder, kSphere } kind = Kind::kBox;
  std::string name;  // "table", "turntable", "wall", "floor", "distractor", ...
  Pose pose = Pose::Identity();  // solid frame -> world; a plane is z = 0 of its frame, normal +z
  Vec3 half_extents = Vec3::Zero();  // kBox
  double radius = 0, half_height = 0;  // kCylinder (axis z), kSphere (radius)
  Material side, top;
  bool markers = false;  // fiducial markers at the corners of the top face (kBox)
  uint64_t marker_seed = 0;
};

struct Light {
  Vec3 position = Vec3(0, 0, 2);  // a lamp, world
  Vec3 colour = Vec3(1, 1, 1);    // linear, at 1 m
  double intensity = 3;
  Vec3 ambient = Vec3(0.25, 0.25, 0.25);
  double softness = 8;  // the penumbra of tool shadows (larger: harder)
};

// How the frame is captured beyond the geometry: the light, and the sensor's exposure, white balance, blur, noise
// and depth noise. A turntable Scene, a table-top scene and the view rendered from either hold one each.
struct Capture {
  Light light;
  double exposure = 1;
  Vec3 white_balance = Vec3::Ones();
  double blur_sigma = 0.7, noise_sigma = 2.5;  // colour image: pixels, 8-bit levels
  bool depth_noise = true;                     // false: exact depth (rounded to whole mm), no holes
};

struct Scene {
  std::string tool_name;  // "knife_01"
  ToolModel tool;
  CameraIntrinsics intrinsics;
  Pose world_from_camera = Pose::Identity();
  std::vector<Solid> solids;
  int turntable = -1;             // index into solids of what turns (box or plate), -1: the bare table
  std::string support_kind;       // "box", "plate", "table"
  double support_height = 0;      // z of the surface the tool rests on
  Vec3 turntable_centre = Vec3::Zero();  // world, on the support surface
  Vec2 tool_offset = Vec2::Zero();       // from the turntable centre at frame 1, support plane
  double start_yaw = 0, turn = 0;        // radians
  Capture capture;
};

// The scene of one tool: camera, support, table, background and lights drawn from `rng` and `options`.
Scene make_scene(const ToolModel& tool, const std::string& tool_name, const SceneOptions& options, Rng& rng);

// A frame's state: the poses of the tool and of the turntable at frame `frame` (1-based) of `frames`.
struct FrameState {
  int frame = 1;
  Pose world_from_tool = Pose::Identity();
  Pose world_from_turntable = Pose::Identity();  // identity when there is no turntable solid
  double yaw = 0;
};
FrameState frame_state(const Scene& scene, int frame, int frames);

}  // namespace affctx::sim
