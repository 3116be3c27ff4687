#include "sim/scene.h"

#include <algorithm>
#include <cmath>

#include "sim/colour.h"
#include "sim/model_kit.h"

namespace affctx::sim {

namespace {

using kit::surface;


// Light wood, white or grey laminate, or a dark top.
Material table_top(Rng& rng, bool textures) {
  static const Vec3 tops[] = {srgb(200, 160, 110), srgb(170, 120, 75), srgb(225, 225, 220), srgb(150, 150, 150),
                              srgb(95, 70, 50),    srgb(190, 185, 170)};
  const int k = static_cast<int>(rng.next() % 6);
  const bool grain = textures && (k == 0 || k == 1 || k == 4);
  Material m = surface(vary_colour(rng, tops[k], 0.12), grain ? Texture::kWoodGrain : (textures ? Texture::kNoise : Texture::kPlain),
                       grain ? rng.uniform(0.1, 0.25) : rng.uniform(0.02, 0.08), rng.uniform(0.006, 0.02),
                       rng.uniform(0.02, 0.15));
  return m;
}

Material random_colour(Rng& rng, bool textures) {
  const Vec3 c(rng.uniform(0.02, 0.8), rng.uniform(0.02, 0.8), rng.uniform(0.02, 0.8));
  return surface(c, textures && rng.bernoulli(0.4) ? Texture::kNoise : Texture::kPlain, rng.uniform(0.05, 0.2),
                 rng.uniform(0.005, 0.03), rng.uniform(0.02, 0.4));
}

Pose translation(const Vec3& t) {
  Pose p = Pose::Identity();
  p.translation() = t;
  return p;
}
Pose yaw_about(const Vec3& centre, double yaw) {
  Pose p = Pose::Identity();
  p.linear() = Eigen::AngleAxisd(yaw, Vec3::UnitZ()).toRotationMatrix();
  p.translation() = centre - p.linear() * centre;
  return p;
}
// A plane through `point` facing along `normal`.
Pose plane_pose(const Vec3& point, const Vec3& normal) {
  Pose p = Pose::Identity();
  p.linear() = Eigen::Quaterniond::FromTwoVectors(Vec3::UnitZ(), normal.normalized()).toRotationMatrix();
  p.translation() = point;
  return p;
}

Solid box_solid(std::string name, const Vec3& centre, const Vec3& half, double yaw, const Material& m) {
  Solid s;
  s.kind = Solid::Kind::kBox;
  s.name = std::move(name);
  s.pose = translation(centre);
  s.pose.linear() = Eigen::AngleAxisd(yaw, Vec3::UnitZ()).toRotationMatrix();
  s.half_extents = half;
  s.side = s.top = m;
  return s;
}
Solid cylinder_solid(std::string name, const Vec3& centre, double radius, double half_height, const Material& m) {
  Solid s;
  s.kind = Solid::Kind::kCylinder;
  s.name = std::move(name);
  s.pose = translation(centre);
  s.radius = radius;
  s.half_height = half_height;
  s.side = s.top = m;
  return s;
}

// What the support leaves for the layout around it.
struct SupportReach {
  double radius = 0;  // how far the tool may sit off the support's centre, plus half the tool
  double reach = 0;   // how far from the centre the support reaches (its corners)
};

// The support, centred on the world origin: a turntable box, a turntable plate or the bare table.
SupportReach place_support(Scene& scene, const SceneOptions& options, Rng& rng) {
  const bool tex = options.textures;
  SupportReach support;
  const double pick = rng.uniform();
  if (pick < options.p_box) {
    const double half = rng.uniform(0.13, 0.2), height = rng.uniform(0.08, 0.18);
    static const Vec3 blues[] = {srgb(30, 70, 160), srgb(40, 90, 190), srgb(20, 50, 120), srgb(60, 110, 200)};
    const Vec3 colour = rng.bernoulli(0.75) ? vary_colour(rng, blues[rng.next() % 4], 0.15)
                                            : Vec3(rng.uniform(0.02, 0.6), rng.uniform(0.02, 0.6), rng.uniform(0.02, 0.6));
    Solid box = box_solid("turntable", Vec3(0, 0, height / 2), Vec3(half, half * rng.uniform(0.85, 1.15), height / 2),
                          rng.uniform(0, 2 * kPi), surface(colour, tex ? Texture::kNoise : Texture::kPlain, 0.04, 0.01));
    box.markers = tex;
    box.marker_seed = rng.next();
    scene.solids.push_back(box);
    scene.support_kind = "box";
    scene.support_height = height;
    support.radius = half;
    support.reach = half * 1.15 * std::sqrt(2.0);
  } else if (pick < options.p_box + options.p_plate) {
    const double radius = rng.uniform(0.13, 0.22), half_height = rng.uniform(0.004, 0.012);
    static const Vec3 plates[] = {srgb(230, 230, 225), srgb(60, 60, 65), srgb(40, 80, 170), srgb(170, 130, 90)};
    Material m = surface(vary_colour(rng, plates[rng.next() % 4], 0.1), tex ? Texture::kNoise : Texture::kPlain, 0.03, 0.01,
                         rng.uniform(0.02, 0.3));
    scene.solids.push_back(cylinder_solid("turntable", Vec3(0, 0, half_height), radius, half_height, m));
    scene.support_kind = "plate";
    scene.support_height = 2 * half_height;
    support.radius = radius * 0.7;
    support.reach = radius;
  } else {
    scene.support_kind = "table";
    support.radius = 0.2;
    support.reach = 0.15;
  }
  return support;
}

// Where the table ended up: its centre off the world origin, and how far from that centre it reaches.
struct TableLayout {
  Vec2 shift = Vec2::Zero();
  double reach = 0;
};

// The table under the support, a little off centre, round or rectangular; its rim in light wood.
TableLayout place_table(Scene& scene, double support_reach, bool tex, Rng& rng) {
  TableLayout table;
  table.shift = Vec2(rng.uniform(-0.12, 0.12), rng.uniform(-0.12, 0.12));
  const Vec2& table_shift = table.shift;
  const double thickness = rng.uniform(0.02, 0.04);
  Material top = table_top(rng, tex);
  Material rim = surface(vary_colour(rng, srgb(205, 170, 120), 0.15), tex ? Texture::kWoodGrain : Texture::kPlain, 0.15, 0.004);
  if (rng.bernoulli(0.6)) {
    const double radius = std::max(support_reach + 0.15, rng.uniform(0.45, 0.75));
    Solid t = cylinder_solid("table", Vec3(table_shift.x(), table_shift.y(), -thickness / 2), radius, thickness / 2, rim);
    t.top = top;
    scene.solids.push_back(t);
    table.reach = radius;
  } else {
    const Vec3 half(std::max(support_reach + 0.15, rng.uniform(0.4, 0.8)),
                    std::max(support_reach + 0.15, rng.uniform(0.35, 0.6)), thickness / 2);
    Solid t = box_solid("table", Vec3(table_shift.x(), table_shift.y(), -thickness / 2), half, rng.uniform(0, kPi), rim);
    t.top = top;
    scene.solids.push_back(t);
    table.reach = half.head<2>().norm();
  }
  return table;
}

// Where the camera stands: its azimuth around the support, and its eye point (world).
struct CameraPlacement {
  double azimuth = 0;
  Vec3 eye = Vec3::Zero();
};

// The camera looks at the tool from `azimuth`, down by `elevation`, rolled a little; the tool's offset on the
// support is drawn here too, since the camera looks at it.
CameraPlacement place_camera(Scene& scene, const SceneOptions& options, double support_radius, double tool_radius,
                             Rng& rng) {
  const double azimuth = rng.uniform(0, 2 * kPi);
  const double elevation = radians(options.elevation_deg.draw(rng));
  const double distance = options.distance_m.draw(rng);
  const double offset_room = std::max(0.0, std::min(0.03, support_radius - tool_radius * 0.5));
  scene.tool_offset = Vec2(rng.uniform(-offset_room, offset_room), rng.uniform(-offset_room, offset_room));
  const Vec3 look = Vec3(scene.tool_offset.x(), scene.tool_offset.y(), scene.support_height + 0.02) +
                    Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-0.3, 0.3)) * options.look_jitter_m;
  const Vec3 eye = look + distance * Vec3(std::cos(elevation) * std::cos(azimuth),
                                          std::cos(elevation) * std::sin(azimuth), std::sin(elevation));
  const Vec3 forward = (look - eye).normalized();
  Vec3 right = forward.cross(Vec3::UnitZ()).normalized();
  Vec3 down = forward.cross(right);
  const double roll = radians(options.roll_deg.draw(rng));
  const Vec3 r2 = std::cos(roll) * right + std::sin(roll) * down, d2 = -std::sin(roll) * right + std::cos(roll) * down;
  scene.world_from_camera.linear().col(0) = r2;
  scene.world_from_camera.linear().col(1) = d2;
  scene.world_from_camera.linear().col(2) = forward;
  scene.world_from_camera.translation() = eye;
  return {azimuth, eye};
}

// The floor, and a wall behind the table as seen from the camera (sometimes a second one, a corner), maybe with
// a power outlet.
void add_floor_and_walls(Scene& scene, double floor_z, const TableLayout& table, const Vec3& toward_camera, bool tex,
                         Rng& rng) {
  const Vec2& table_shift = table.shift;
  static const Vec3 floors[] = {srgb(110, 100, 90), srgb(70, 70, 75), srgb(150, 120, 90), srgb(160, 160, 155)};
  Solid floor;
  floor.kind = Solid::Kind::kPlane;
  floor.name = "floor";
  floor.pose = plane_pose(Vec3(0, 0, floor_z), Vec3::UnitZ());
  floor.side = floor.top = surface(vary_colour(rng, floors[rng.next() % 4], 0.15), tex ? Texture::kNoise : Texture::kPlain,
                                   0.15, 0.02);
  scene.solids.push_back(floor);
  static const Vec3 walls[] = {srgb(170, 170, 168), srgb(200, 195, 185), srgb(140, 145, 150), srgb(220, 220, 215),
                               srgb(180, 170, 150)};
  const int n_walls = rng.bernoulli(0.3) ? 2 : 1;
  const Vec3 wall_colour = vary_colour(rng, walls[rng.next() % 5], 0.1);
  for (int w = 0; w < n_walls; ++w) {
    const double turn = (w == 0 ? 0 : (rng.bernoulli(0.5) ? 1 : -1) * kPi / 2) + rng.uniform(-0.35, 0.35);
    const Vec3 normal = Eigen::AngleAxisd(turn, Vec3::UnitZ()) * toward_camera;
    const double gap = table.reach + rng.uniform(0.1, 0.9);
    Solid wall;
    wall.kind = Solid::Kind::kPlane;
    wall.name = "wall";
    wall.pose = plane_pose(Vec3(table_shift.x(), table_shift.y(), 0) - normal * gap, normal);
    wall.side = wall.top = surface(wall_colour, tex ? Texture::kNoise : Texture::kPlain, 0.05, 0.05);
    scene.solids.push_back(wall);
    if (w == 0 && rng.bernoulli(0.6)) {  // a power outlet on the wall
      const Vec3 tangent = normal.cross(Vec3::UnitZ()).normalized();
      const Vec3 at = wall.pose.translation() + normal * 0.005 + tangent * rng.uniform(-0.5, 0.5) +
                      Vec3(0, 0, rng.uniform(-0.3, 0.3));
      Solid outlet = box_solid("outlet", at, Vec3(0.04, 0.006, 0.04), std::atan2(normal.y(), normal.x()) + kPi / 2,
                               surface(srgb(235, 235, 230), Texture::kPlain, 0, 0.01, 0.2));
      scene.solids.push_back(outlet);
    }
  }
}

// Distractors: on the table away from the support (and never between the camera and the tool), or on the
// floor beyond the table.
void add_distractors(Scene& scene, const SceneOptions& options, double floor_z, double support_reach,
                     const TableLayout& table, const Vec3& toward_camera, Rng& rng) {
  const bool tex = options.textures;
  const Vec2& table_shift = table.shift;
  const double table_reach = table.reach;
  const int distractors = static_cast<int>(std::lround(options.distractors.draw(rng)));
  for (int k = 0; k < distractors; ++k) {
    const bool on_floor = rng.bernoulli(0.35);
    const double size = on_floor ? rng.uniform(0.08, 0.3) : rng.uniform(0.025, 0.09);
    Vec2 where;
    bool placed = false;
    for (int attempt = 0; attempt < 20 && !placed; ++attempt) {
      const double a = rng.uniform(0, 2 * kPi);
      const double r = on_floor ? table_reach + size + rng.uniform(0.05, 0.6)
                                : rng.uniform(support_reach + size + 0.04, std::max(support_reach + size + 0.05,
                                                                                     table_reach * 0.8 - size));
      where = table_shift + r * Vec2(std::cos(a), std::sin(a));
      const Vec2 from_centre = where.normalized();
      placed = from_centre.dot(toward_camera.head<2>()) < 0.3;  // behind or beside the tool, as the camera sees it
    }
    if (!placed) continue;
    const double base = on_floor ? floor_z : 0.0;
    const Material m = random_colour(rng, tex);
    const int shape = static_cast<int>(rng.next() % 3);
    if (shape == 0) {
      const Vec3 half(size / 2, size / 2 * rng.uniform(0.5, 1.5), size / 2 * rng.uniform(0.5, 2.0));
      scene.solids.push_back(box_solid("distractor", Vec3(where.x(), where.y(), base + half.z()), half,
                                       rng.uniform(0, kPi), m));
    } else if (shape == 1) {
      const double hh = size / 2 * rng.uniform(0.6, 2.0);
      scene.solids.push_back(cylinder_solid("distractor", Vec3(where.x(), where.y(), base + hh), size / 2, hh, m));
    } else {
      Solid s;
      s.kind = Solid::Kind::kSphere;
      s.name = "distractor";
      s.radius = size / 2;
      s.pose = translation(Vec3(where.x(), where.y(), base + size / 2));
      s.side = s.top = m;
      scene.solids.push_back(s);
    }
  }
}

// A lamp above the table and ambient light; the camera's exposure, white balance, blur and noise. Without
// random lighting, a fixed lamp above the camera's eye.
void light_scene(Capture& c, const SceneOptions& options, const Vec3& centre, const Vec3& eye, Rng& rng) {
  if (options.random_lighting) {
    const double a = rng.uniform(0, 2 * kPi), r = rng.uniform(0.2, 1.4);
    c.light.position = Vec3(r * std::cos(a), r * std::sin(a), rng.uniform(1.0, 2.2));
    c.light.colour = Vec3(1, rng.uniform(0.9, 1.0), rng.uniform(0.75, 1.0));
    c.light.intensity = rng.uniform(0.7, 1.4) * (c.light.position - centre).squaredNorm();
    const double ambient = rng.uniform(0.15, 0.45);
    c.light.ambient = ambient * Vec3(rng.uniform(0.9, 1.05), 1, rng.uniform(0.9, 1.1));
    c.light.softness = rng.uniform(4, 16);
    c.exposure = rng.uniform(0.8, 1.2);
    c.white_balance = Vec3(rng.uniform(0.9, 1.1), 1, rng.uniform(0.9, 1.1));
    c.blur_sigma = rng.uniform(0.4, 1.0);
    c.noise_sigma = rng.uniform(1.5, 4);
  } else {
    c.light.position = eye + Vec3(0, 0, 0.6);
    c.light.intensity = (c.light.position - centre).squaredNorm();
    c.light.ambient = Vec3::Constant(0.3);
  }
}

}  // namespace

// The draws from `rng` happen in a fixed order (support, table, floor height, camera, room, distractors, light,
// turn): a dataset is reproduced from its seed only while that order stays.
Scene make_scene(const ToolModel& tool, const std::string& tool_name, const SceneOptions& options, Rng& rng) {
  Scene scene;
  scene.tool_name = tool_name;
  scene.tool = tool;
  scene.intrinsics = options.intrinsics;
  scene.capture.depth_noise = options.depth_noise;
  const bool tex = options.textures;
  const Vec2 tool_half((tool.aabb_max.x() - tool.aabb_min.x()) / 2, (tool.aabb_max.y() - tool.aabb_min.y()) / 2);
  const double tool_radius = tool_half.norm();

  const SupportReach support = place_support(scene, options, rng);
  scene.turntable = scene.support_kind == "table" ? -1 : 0;
  scene.turntable_centre = Vec3(0, 0, scene.support_height);
  const TableLayout table = place_table(scene, support.reach, tex, rng);
  const double floor_z = -rng.uniform(0.70, 0.78);
  const CameraPlacement camera = place_camera(scene, options, support.radius, tool_radius, rng);
  const Vec3 toward_camera(std::cos(camera.azimuth), std::sin(camera.azimuth), 0);
  add_floor_and_walls(scene, floor_z, table, toward_camera, tex, rng);
  add_distractors(scene, options, floor_z, support.reach, table, toward_camera, rng);
  light_scene(scene.capture, options, Vec3(0, 0, scene.support_height), camera.eye, rng);
  scene.start_yaw = rng.uniform(0, 2 * kPi);
  scene.turn = radians(options.turn_deg.draw(rng)) * (rng.bernoulli(0.5) ? 1 : -1);
  return scene;
}

FrameState frame_state(const Scene& scene, int frame, int frames) {
  FrameState s;
  s.frame = frame;
  s.yaw = scene.turn * (frame - 1) / std::max(1, frames);
  const Pose turn = yaw_about(scene.turntable_centre, s.yaw);
  Pose tool = translation(Vec3(scene.tool_offset.x(), scene.tool_offset.y(), scene.support_height));
  tool.linear() = Eigen::AngleAxisd(scene.start_yaw, Vec3::UnitZ()).toRotationMatrix();
  s.world_from_tool = turn * tool;
  s.world_from_turntable = scene.turntable >= 0 ? turn : Pose::Identity();
  return s;
}

}  // namespace affctx::sim
