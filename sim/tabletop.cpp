#include "sim/tabletop.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>
#include <stdexcept>

#include "sim/colour.h"
#include "sim/model_kit.h"
#include "sim/placement.h"
#include "sim/render.h"
#include "sim/unseen_models.h"

namespace affctx::sim {

namespace {

using kit::surface;


Pose pose_on_table(const Vec2& xy, double yaw) {
  Pose p = Pose::Identity();
  p.linear() = Eigen::AngleAxisd(yaw, Vec3::UnitZ()).toRotationMatrix();
  p.translation() = Vec3(xy.x(), xy.y(), 0);
  return p;
}

// The table (its top at z = 0, reaching 10 cm beyond the area objects rest in), the floor below it and a wall
// behind it as the camera sees it.
void add_room(TabletopScene& scene, const TabletopSpec& spec, Rng& rng) {
  const bool tex = spec.textures;
  static const Vec3 tops[] = {srgb(200, 160, 110), srgb(170, 120, 75), srgb(225, 225, 220), srgb(150, 150, 150),
                              srgb(190, 185, 170), srgb(120, 125, 130)};
  const int k = static_cast<int>(rng.next() % 6);
  const bool grain = tex && k < 2;
  Solid table;
  table.kind = Solid::Kind::kBox;
  table.name = "table";
  const double thickness = rng.uniform(0.02, 0.04);
  table.half_extents = Vec3(spec.table_half_size.x() + 0.1, spec.table_half_size.y() + 0.1, thickness / 2);
  table.pose.translation() = Vec3(0, 0, -thickness / 2);
  table.top = surface(vary_colour(rng, tops[k], 0.1), grain ? Texture::kWoodGrain : (tex ? Texture::kNoise : Texture::kPlain),
                      grain ? rng.uniform(0.1, 0.2) : rng.uniform(0.02, 0.06), rng.uniform(0.006, 0.02),
                      rng.uniform(0.02, 0.12));
  table.side = surface(vary_colour(rng, srgb(205, 170, 120), 0.15), tex ? Texture::kWoodGrain : Texture::kPlain, 0.15,
                       0.004, 0.05);
  scene.solids.push_back(table);

  Solid floor;
  floor.kind = Solid::Kind::kPlane;
  floor.name = "floor";
  floor.pose.translation() = Vec3(0, 0, -rng.uniform(0.70, 0.78));
  floor.side = floor.top = surface(vary_colour(rng, srgb(110, 100, 90), 0.2), tex ? Texture::kNoise : Texture::kPlain,
                                   0.15, 0.02, 0.03);
  scene.solids.push_back(floor);

  // Facing the camera's horizontal direction, beyond the table's far edge.
  const Vec3 eye = scene.world_from_camera.translation();
  Vec3 toward(eye.x(), eye.y(), 0);
  toward = toward.norm() > 1e-6 ? Vec3(toward.normalized()) : Vec3(Vec3::UnitX());
  Solid wall;
  wall.kind = Solid::Kind::kPlane;
  wall.name = "wall";
  wall.pose.linear() = Eigen::Quaterniond::FromTwoVectors(Vec3::UnitZ(), toward).toRotationMatrix();
  wall.pose.translation() = -toward * (spec.table_half_size.norm() + rng.uniform(0.3, 0.8));
  wall.side = wall.top = surface(vary_colour(rng, srgb(190, 188, 180), 0.1), tex ? Texture::kNoise : Texture::kPlain,
                                 0.05, 0.05, 0.03);
  scene.solids.push_back(wall);
}

void add_lights(TabletopScene& scene, const TabletopSpec& spec, Rng& rng) {
  Capture& c = scene.capture;
  if (spec.random_lighting) {
    const double a = rng.uniform(0, 2 * kPi), r = rng.uniform(0.1, 1.0);
    c.light.position = Vec3(r * std::cos(a), r * std::sin(a), rng.uniform(1.2, 2.2));
    c.light.colour = Vec3(1, rng.uniform(0.9, 1.0), rng.uniform(0.8, 1.0));
    c.light.intensity = rng.uniform(0.8, 1.3) * c.light.position.squaredNorm();
    c.light.ambient = rng.uniform(0.15, 0.4) * Vec3(rng.uniform(0.9, 1.05), 1, rng.uniform(0.9, 1.1));
    c.light.softness = rng.uniform(4, 16);
    c.exposure = rng.uniform(0.85, 1.15);
    c.white_balance = Vec3(rng.uniform(0.92, 1.08), 1, rng.uniform(0.92, 1.08));
    c.blur_sigma = rng.uniform(0.4, 0.9);
    c.noise_sigma = rng.uniform(1.5, 3.5);
  } else {
    c.light.position = scene.world_from_camera.translation() + Vec3(0, 0, 0.6);
    c.light.intensity = c.light.position.squaredNorm();
    c.light.ambient = Vec3::Constant(0.3);
  }
}

std::string with_count(std::map<std::string, int>& counts, const std::string& name) {
  return name + "_" + std::to_string(++counts[name]);
}

}  // namespace

Pose TabletopCamera::pose() const {
  if (world_from_camera) return *world_from_camera;
  const double el = radians(elevation_deg), az = radians(azimuth_deg), roll = radians(roll_deg);
  const Vec3 eye = look_at + distance_m * Vec3(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
  const Vec3 forward = (look_at - eye).normalized();
  // forward x up, written out so that it stays defined looking straight down.
  const Vec3 right(-std::sin(az), std::cos(az), 0);
  const Vec3 down = forward.cross(right);
  Pose p = Pose::Identity();
  p.linear().col(0) = std::cos(roll) * right + std::sin(roll) * down;
  p.linear().col(1) = -std::sin(roll) * right + std::cos(roll) * down;
  p.linear().col(2) = forward;
  p.translation() = eye;
  return p;
}

bool is_tabletop_object(const std::string& name) {
  const auto& umd = tool_categories();
  return std::find(umd.begin(), umd.end(), name) != umd.end() || is_unseen_object(name);
}

TabletopScene make_tabletop(const TabletopSpec& spec, uint64_t seed) {
  if (!(spec.table_half_size.minCoeff() > 0))
    throw std::invalid_argument("make_tabletop: the table's half size must be positive");
  for (const TabletopItem& item : spec.objects)
    if (!is_tabletop_object(item.name))
      throw std::invalid_argument("make_tabletop: unknown object '" + item.name +
                                  "' (a UMD category such as knife, or an unseen object such as screwdriver)");
  for (const TabletopItem& item : spec.props)
    if (std::find(prop_kinds().begin(), prop_kinds().end(), item.name) == prop_kinds().end())
      throw std::invalid_argument("make_tabletop: unknown prop '" + item.name + "' (one of peg, string, beans)");
  if (spec.random_objects < 0) throw std::invalid_argument("make_tabletop: random_objects must be >= 0");

  TabletopScene scene;
  scene.seed = seed;
  scene.intrinsics = spec.camera.intrinsics;
  scene.world_from_camera = spec.camera.pose();
  scene.table_half_size = spec.table_half_size;
  scene.capture.depth_noise = spec.depth_noise;
  // Separate streams, so that the models do not change when, say, the lighting draws one more number.
  Rng rng(seed ^ 0x7AB1E70Dull);
  Rng pick_rng(rng.next()), model_rng(rng.next()), place_rng(rng.next()), room_rng(rng.next());

  std::vector<TabletopItem> objects = spec.objects;
  if (spec.random_objects > 0) {
    const std::vector<std::string>& names = spec.random_unseen ? unseen_object_names() : tool_categories();
    std::vector<std::string> pool;
    for (int k = 0; k < spec.random_objects; ++k) {
      if (pool.empty()) pool = names;  // without repeats until every name is drawn, then over again
      const size_t pick = static_cast<size_t>(pick_rng.uniform_int(0, static_cast<int64_t>(pool.size()) - 1));
      objects.push_back({pool[pick], std::nullopt});
      pool.erase(pool.begin() + static_cast<std::ptrdiff_t>(pick));
    }
  }

  std::map<std::string, int> counts;
  std::vector<PlacementRequest> requests;
  for (const TabletopItem& item : objects) {
    TabletopObject o;
    o.category = item.name;
    o.unseen = is_unseen_object(item.name);
    o.name = with_count(counts, item.name);
    Rng object_rng(model_rng.next());
    o.model = o.unseen ? build_unseen_model(item.name, object_rng) : build_tool_model(item.name, object_rng);
    o.instance = static_cast<int>(scene.objects.size()) + 1;
    requests.push_back({(o.model.aabb_max - o.model.aabb_min).head<2>() / 2, item.pose});
    scene.objects.push_back(std::move(o));
  }
  for (const TabletopItem& item : spec.props) {
    TabletopProp p;
    p.name = with_count(counts, item.name);
    Rng prop_rng(model_rng.next());
    p.prop = build_prop(item.name, prop_rng);
    p.instance = static_cast<int>(objects.size() + scene.props.size()) + 1;
    requests.push_back({(p.prop.model.aabb_max - p.prop.model.aabb_min).head<2>() / 2, item.pose});
    scene.props.push_back(std::move(p));
  }
  if (requests.size() > 255) throw std::invalid_argument("make_tabletop: at most 255 objects and props (8-bit instances)");

  int failed = -1;
  const auto footprints = place_footprints(requests, spec.table_half_size, spec.margin_m, place_rng, 300, 20, &failed);
  if (!footprints) {
    const size_t i = static_cast<size_t>(failed);
    const std::string name = i < scene.objects.size() ? scene.objects[i].name : scene.props[i - scene.objects.size()].name;
    std::ostringstream what;
    what << "make_tabletop: cannot place " << name << " (" << 2 * requests[i].half.x() << " x " << 2 * requests[i].half.y()
         << " m) on the " << 2 * spec.table_half_size.x() << " x " << 2 * spec.table_half_size.y() << " m table "
         << (requests[i].fixed ? "at its fixed pose: it overlaps another or leaves the table"
                               : "without overlapping the others; use fewer objects or a larger table");
    throw std::runtime_error(what.str());
  }
  for (size_t i = 0; i < requests.size(); ++i) {
    const Pose pose = pose_on_table((*footprints)[i].centre, (*footprints)[i].yaw);
    if (i < scene.objects.size()) {
      scene.objects[i].world_from_object = pose;
    } else {
      TabletopProp& p = scene.props[i - scene.objects.size()];
      p.world_from_prop = pose;
      p.target_world = pose * p.prop.target;
    }
  }
  add_room(scene, spec, room_rng);
  add_lights(scene, spec, room_rng);
  return scene;
}

TabletopFrame render_tabletop(const TabletopScene& scene) {
  RenderView view;
  view.intrinsics = scene.intrinsics;
  view.world_from_camera = scene.world_from_camera;
  for (const Solid& s : scene.solids) view.solids.push_back({&s, s.pose});
  for (const TabletopObject& o : scene.objects) view.tools.push_back({&o.model, o.world_from_object});
  for (const TabletopProp& p : scene.props) view.tools.push_back({&p.prop.model, p.world_from_prop});
  view.capture = scene.capture;
  view.exact_penumbra = true;  // tall props (posts, pegs) would ring their shadows otherwise
  RenderedFrame rendered = render_view(view, scene.seed ^ 0x7E4D3Bull);

  TabletopFrame frame;
  frame.bgr = rendered.bgr;
  frame.depth = rendered.depth;
  frame.label = rendered.label;
  // Tools are objects then props, so the instance is the tool's index + 1.
  rendered.tool.convertTo(frame.instance, CV_8U, 1, 1);
  return frame;
}

}  // namespace affctx::sim
