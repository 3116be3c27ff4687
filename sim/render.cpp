#include "sim/render.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <opencv2/imgproc.hpp>

#include "sim/textures.h"

namespace affctx::sim {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kHitEps = 2e-5;         // a sphere-traced hit: within 0.02 mm of the surface
constexpr double kProjectorBaseline = 0.075;  // Kinect v1: the IR projector 7.5 cm to the camera's right
constexpr double kDisparityStep = 0.00287;    // 1/z quantum (1/m): 1/8 pixel of disparity at f = 580, b = 7.5 cm

// ---- the frame's geometry in world coordinates ----------------------------------------------------------------
struct PreparedSolid {
  const Solid* solid;
  Eigen::Matrix3d local_from_world_r;
  Vec3 local_from_world_t;
  Eigen::Matrix3d world_from_local_r;
  bool occluder;  // planes (floor, walls) cast no shadows worth tracing
  cv::Rect screen;
};

struct PreparedPart {
  const ToolPart* part;
  Eigen::Matrix3d part_from_world_r;
  Vec3 part_from_world_t;
  Vec3 centre;
  double radius;
};

// One tool of the view: its parts in world coordinates, their bounding box and its image.
struct PreparedTool {
  std::vector<PreparedPart> parts;
  Vec3 lo, hi;
  cv::Rect screen;
  Pose tool_from_world;
};

struct World {
  std::vector<PreparedSolid> solids;
  std::vector<PreparedTool> tools;
  Vec3 eye, projector;
  bool exact_penumbra = false;
};

struct Hit {
  double t = kInf;
  Vec3 point, normal;    // world
  Vec3 local;            // in the solid's or part's frame (textures move with the object)
  const Material* material = nullptr;
  int tool = -1;         // index of the tool hit, or -1 for a solid
  int part = -1;         // its part's index
  int solid = -1;
};

bool ray_box(const Vec3& lo, const Vec3& hi, const Vec3& o, const Vec3& d, double* t0, double* t1) {
  double near = 0, far = *t1;
  for (int k = 0; k < 3; ++k) {
    const double inv = 1.0 / d[k];
    double a = (lo[k] - o[k]) * inv, b = (hi[k] - o[k]) * inv;
    if (a > b) std::swap(a, b);
    near = std::max(near, a);
    far = std::min(far, b);
    if (near > far) return false;
  }
  *t0 = near;
  *t1 = far;
  return true;
}

// Ray against a solid in its own frame: distance t along the unit direction, and the local normal.
bool intersect_local(const Solid& s, const Vec3& o, const Vec3& d, double t_max, double* t_out, Vec3* n_out) {
  constexpr double eps = 1e-7;
  switch (s.kind) {
    case Solid::Kind::kPlane: {
      if (d.z() >= -1e-12) return false;
      const double t = -o.z() / d.z();
      if (t <= eps || t >= t_max) return false;
      *t_out = t;
      *n_out = Vec3::UnitZ();
      return true;
    }
    case Solid::Kind::kBox: {
      double near = -kInf, far = kInf;
      int axis = 0;
      for (int k = 0; k < 3; ++k) {
        const double h = s.half_extents[k];
        if (std::abs(d[k]) < 1e-15) {
          if (std::abs(o[k]) > h) return false;
          continue;
        }
        double a = (-h - o[k]) / d[k], b = (h - o[k]) / d[k];
        if (a > b) std::swap(a, b);
        if (a > near) {
          near = a;
          axis = k;
        }
        far = std::min(far, b);
      }
      if (near > far || near <= eps || near >= t_max) return false;
      *t_out = near;
      *n_out = Vec3::Zero();
      (*n_out)[axis] = d[axis] > 0 ? -1 : 1;
      return true;
    }
    case Solid::Kind::kCylinder: {
      double best = t_max;
      bool found = false;
      const double a = d.x() * d.x() + d.y() * d.y();
      if (a > 1e-15) {
        const double b = o.x() * d.x() + o.y() * d.y(), c = o.x() * o.x() + o.y() * o.y() - s.radius * s.radius;
        const double disc = b * b - a * c;
        if (disc >= 0) {
          const double t = (-b - std::sqrt(disc)) / a;
          if (t > eps && t < best && std::abs(o.z() + t * d.z()) <= s.half_height) {
            best = t;
            *n_out = Vec3(o.x() + t * d.x(), o.y() + t * d.y(), 0) / s.radius;
            found = true;
          }
        }
      }
      if (std::abs(d.z()) > 1e-15) {
        for (double cap : {s.half_height, -s.half_height}) {
          const double t = (cap - o.z()) / d.z();
          if (t <= eps || t >= best || (cap > 0) != (d.z() < 0)) continue;
          const double x = o.x() + t * d.x(), y = o.y() + t * d.y();
          if (x * x + y * y <= s.radius * s.radius) {
            best = t;
            *n_out = Vec3(0, 0, cap > 0 ? 1 : -1);
            found = true;
          }
        }
      }
      if (found) *t_out = best;
      return found;
    }
    case Solid::Kind::kSphere: {
      const double b = o.dot(d), c = o.squaredNorm() - s.radius * s.radius, disc = b * b - c;
      if (disc < 0) return false;
      const double t = -b - std::sqrt(disc);
      if (t <= eps || t >= t_max) return false;
      *t_out = t;
      *n_out = (o + t * d) / s.radius;
      return true;
    }
  }
  return false;
}

// The tool's distance at a world point, and the nearest part; parts whose bounding sphere is farther than
// `exact_within` give that sphere's distance.
double tool_distance(const PreparedTool& w, const Vec3& p, int* nearest, double exact_within = 0.01) {
  double best = kInf;
  for (size_t k = 0; k < w.parts.size(); ++k) {
    const PreparedPart& q = w.parts[k];
    const double bound = (p - q.centre).norm() - q.radius;
    if (bound >= best) continue;
    // Far from a part its bounding sphere is a good enough (and much cheaper) lower bound.
    const double d = bound > exact_within ? bound : sdf(q.part->shape, q.part_from_world_r * p + q.part_from_world_t);
    if (d < best) {
      best = d;
      if (nearest) *nearest = static_cast<int>(k);
    }
  }
  return best;
}

bool trace_tool(const PreparedTool& w, const Vec3& o, const Vec3& d, double t_max, double* t_hit, int* part) {
  double t0 = 0, t1 = t_max;
  if (w.parts.empty() || !ray_box(w.lo, w.hi, o, d, &t0, &t1)) return false;
  double t = t0;
  for (int step = 0; step < 400 && t <= t1; ++step) {
    int nearest = -1;
    const double dist = tool_distance(w, o + t * d, &nearest);
    if (dist < kHitEps) {
      *t_hit = t;
      *part = nearest;
      return true;
    }
    t += dist;
  }
  return false;
}

// How much of the lamp a point sees past one tool: 0 in its shadow, 1 in the open, soft in between. The
// penumbra darkens where softness * h / t < 1; a bounding sphere's distance there, much less than a long part's
// own, casts a false ring of penumbra around the part's shadow, which exact_penumbra avoids.
double tool_visibility(const PreparedTool& w, const Vec3& o, const Vec3& d, double t_max, double softness,
                       bool exact_penumbra) {
  double t0 = 0, t1 = t_max;
  if (w.parts.empty() || !ray_box(w.lo, w.hi, o, d, &t0, &t1)) return 1;
  double t = std::max(t0, 1e-4), visible = 1;
  for (int step = 0; step < 128 && t < t1; ++step) {
    const double h = tool_distance(w, o + t * d, nullptr, exact_penumbra ? std::max(0.01, t / softness) : 0.01);
    if (h < kHitEps) return 0;
    visible = std::min(visible, softness * h / t);
    t += std::clamp(h, 2e-4, 0.05);
  }
  return std::clamp(visible, 0.0, 1.0);
}

// Past all the tools: the darkest of their shadows.
double tools_visibility(const World& w, const Vec3& o, const Vec3& d, double t_max, double softness) {
  double visible = 1;
  for (const PreparedTool& tool : w.tools) {
    visible = std::min(visible, tool_visibility(tool, o, d, t_max, softness, w.exact_penumbra));
    if (visible == 0) break;
  }
  return visible;
}

bool solids_block(const World& w, const Vec3& o, const Vec3& d, double t_max) {
  for (const PreparedSolid& s : w.solids) {
    if (!s.occluder) continue;
    double t;
    Vec3 n;
    if (intersect_local(*s.solid, s.local_from_world_r * o + s.local_from_world_t, s.local_from_world_r * d, t_max,
                        &t, &n))
      return true;
  }
  return false;
}

Vec3 part_normal(const PreparedTool& w, int k, const Vec3& p) {
  const PreparedPart& q = w.parts[k];
  const Vec3 local = q.part_from_world_r * p + q.part_from_world_t;
  const double h = 1e-5;
  Vec3 g;
  for (int a = 0; a < 3; ++a) {
    Vec3 e = Vec3::Zero();
    e[a] = h;
    g[a] = sdf(q.part->shape, local + e) - sdf(q.part->shape, local - e);
  }
  return (q.part_from_world_r.transpose() * g).normalized();
}

cv::Rect project_box(const RenderView& view, const Vec3& lo, const Vec3& hi, int width, int height) {
  const Pose camera_from_world = view.world_from_camera.inverse();
  const CameraIntrinsics& k = view.intrinsics;
  double u0 = kInf, u1 = -kInf, v0 = kInf, v1 = -kInf;
  for (int c = 0; c < 8; ++c) {
    const Vec3 corner((c & 1) ? hi.x() : lo.x(), (c & 2) ? hi.y() : lo.y(), (c & 4) ? hi.z() : lo.z());
    const Vec3 q = camera_from_world * corner;
    if (q.z() < 0.05) return cv::Rect(0, 0, width, height);  // behind or at the camera: no bound
    const double u = k.fx * q.x() / q.z() + k.cx, v = k.fy * q.y() / q.z() + k.cy;
    u0 = std::min(u0, u);
    u1 = std::max(u1, u);
    v0 = std::min(v0, v);
    v1 = std::max(v1, v);
  }
  const int x0 = std::clamp(static_cast<int>(std::floor(u0)) - 1, 0, width);
  const int x1 = std::clamp(static_cast<int>(std::ceil(u1)) + 2, 0, width);
  const int y0 = std::clamp(static_cast<int>(std::floor(v0)) - 1, 0, height);
  const int y1 = std::clamp(static_cast<int>(std::ceil(v1)) + 2, 0, height);
  return cv::Rect(x0, y0, std::max(0, x1 - x0), std::max(0, y1 - y0));
}

World prepare(const RenderView& view) {
  World w;
  const int width = view.intrinsics.width, height = view.intrinsics.height;
  for (const PlacedSolid& placed : view.solids) {
    const Solid& s = *placed.solid;
    PreparedSolid p;
    p.solid = &s;
    const Pose& world_from_local = placed.world_from_solid;
    p.world_from_local_r = world_from_local.linear();
    p.local_from_world_r = p.world_from_local_r.transpose();
    p.local_from_world_t = -(p.local_from_world_r * world_from_local.translation());
    p.occluder = s.kind != Solid::Kind::kPlane;
    if (p.occluder) {
      Vec3 half = s.kind == Solid::Kind::kBox ? s.half_extents
                  : s.kind == Solid::Kind::kCylinder ? Vec3(s.radius, s.radius, s.half_height)
                                                     : Vec3::Constant(s.radius);
      const Vec3 extent = p.world_from_local_r.cwiseAbs() * half;
      p.screen = project_box(view, world_from_local.translation() - extent, world_from_local.translation() + extent,
                             width, height);
    } else {
      p.screen = cv::Rect(0, 0, width, height);
    }
    w.solids.push_back(p);
  }
  for (const PlacedTool& placed : view.tools) {
    PreparedTool tool;
    tool.tool_from_world = placed.world_from_tool.inverse();  // once per frame, not per tool pixel
    tool.lo = Vec3::Constant(kInf);
    tool.hi = Vec3::Constant(-kInf);
    for (const ToolPart& part : placed.tool->parts) {
      const Pose world_from_part = placed.world_from_tool * part.pose;
      PreparedPart q;
      q.part = &part;
      q.part_from_world_r = world_from_part.linear().transpose();
      q.part_from_world_t = -(q.part_from_world_r * world_from_part.translation());
      Vec3 lo, hi;
      for (int a = 0; a < 3; ++a) {
        const Vec3 e = Vec3::Unit(a);
        hi[a] = support(part.shape, q.part_from_world_r * e) + world_from_part.translation()[a];
        lo[a] = -support(part.shape, -(q.part_from_world_r * e)) + world_from_part.translation()[a];
      }
      q.centre = (lo + hi) / 2;
      q.radius = (hi - lo).norm() / 2;
      tool.lo = tool.lo.cwiseMin(lo);
      tool.hi = tool.hi.cwiseMax(hi);
      tool.parts.push_back(q);
    }
    tool.lo -= Vec3::Constant(1e-3);
    tool.hi += Vec3::Constant(1e-3);
    tool.screen = project_box(view, tool.lo, tool.hi, width, height);
    w.tools.push_back(std::move(tool));
  }
  w.exact_penumbra = view.exact_penumbra;
  w.eye = view.world_from_camera.translation();
  w.projector = view.world_from_camera * Vec3(kProjectorBaseline, 0, 0);
  return w;
}

Hit cast(const World& w, const Vec3& o, const Vec3& d, int u, int v) {
  Hit hit;
  for (size_t k = 0; k < w.solids.size(); ++k) {
    const PreparedSolid& s = w.solids[k];
    if (!s.screen.contains(cv::Point(u, v))) continue;
    double t;
    Vec3 n;
    const Vec3 lo = s.local_from_world_r * o + s.local_from_world_t, ld = s.local_from_world_r * d;
    if (!intersect_local(*s.solid, lo, ld, hit.t, &t, &n)) continue;
    hit.t = t;
    hit.local = lo + t * ld;
    hit.normal = s.world_from_local_r * n;
    hit.solid = static_cast<int>(k);
    hit.tool = -1;
    hit.part = -1;
    hit.material = n.z() > 0.5 ? &s.solid->top : &s.solid->side;
  }
  // Each tool only in front of what is hit so far: the nearest wins.
  for (size_t k = 0; k < w.tools.size(); ++k) {
    const PreparedTool& tool = w.tools[k];
    double t;
    int part;
    if (tool.screen.contains(cv::Point(u, v)) && trace_tool(tool, o, d, hit.t, &t, &part)) {
      hit.t = t;
      hit.tool = static_cast<int>(k);
      hit.part = part;
      hit.solid = -1;
      const PreparedPart& q = tool.parts[part];
      hit.local = q.part_from_world_r * (o + t * d) + q.part_from_world_t;
      hit.normal = part_normal(tool, part, o + t * d);
      hit.material = &q.part->material;
    }
  }
  if (hit.material) hit.point = o + hit.t * d;
  return hit;
}

// The albedo where `hit` lands: the material's texture, or a fiducial marker on a turntable box's top.
Vec3 surface_albedo(const World& w, const Hit& hit) {
  Vec3 albedo = textured_albedo(*hit.material, hit.local);
  if (hit.solid >= 0) {
    const Solid& s = *w.solids[hit.solid].solid;
    Vec3 marker;
    if (s.markers && hit.material == &s.top && marker_albedo(s, hit.local, &marker)) albedo = marker;
  }
  return albedo;
}

// A pixel on a tool: its affordance label and ranks (from the part's regions at the hit, in the tool's frame),
// and which part of which tool it is.
void label_tool_pixel(const World& w, const Hit& hit, int u, int v, RenderedFrame& out) {
  const PreparedTool& tool = w.tools[hit.tool];
  const ToolPart& part = *tool.parts[hit.part].part;
  const std::array<uint8_t, 7>* ranks = nullptr;
  const Vec3 p_tool = tool.tool_from_world * hit.point;
  out.label.at<uint8_t>(v, u) = static_cast<uint8_t>(part_label_at(part, p_tool, &ranks));
  for (int a = 0; a < 7; ++a) out.ranks[a].at<uint8_t>(v, u) = (*ranks)[a];
  out.part.at<int16_t>(v, u) = static_cast<int16_t>(hit.part);
  out.tool.at<int16_t>(v, u) = static_cast<int16_t>(hit.tool);
}

// The probability that a Kinect returns no depth at `hit`: little reflected IR (dark surfaces), mirror-like
// highlights, grazing angles, and the projector's shadow (1: no depth). `n` faces the eye; `lit_specular` is the
// specular term times the lamp's visibility.
float kinect_dropout(const World& w, const Hit& hit, const Vec3& albedo, const Vec3& n, const Vec3& to_eye,
                     double lit_specular) {
  const double luminance = albedo.dot(Vec3(0.3, 0.59, 0.11));
  float p = 0;
  if (luminance < 0.02) p = std::max(p, static_cast<float>(0.9 * (1 - luminance / 0.02)));
  if (lit_specular > 0.5) p = std::max(p, 0.7f);
  const double facing = std::abs(n.dot(to_eye));
  if (facing < 0.15) p = std::max(p, static_cast<float>(1 - facing / 0.15));
  const Vec3 to_projector = w.projector - hit.point;
  const double proj_dist = to_projector.norm();
  const Vec3 pd = to_projector / proj_dist;
  const Vec3 start = hit.point + n * 2e-4;
  if (n.dot(pd) <= 0 || solids_block(w, start, pd, proj_dist) || tools_visibility(w, start, pd, proj_dist, 1e6) < 1)
    p = 1;
  return p;
}

// What ray casting a view leaves for the colour and depth passes.
struct CastImages {
  cv::Mat colour;  // CV_32FC3, linear BGR as shaded
  cv::Mat z_m;     // CV_64F, camera z of the surface, 0 where nothing is hit
  cv::Mat drop_p;  // CV_32F, probability that the Kinect returns no depth here
};

// One ray per pixel: the surface hit, shaded by the lamp (with shadows) and ambient light; the tool labels into
// `out` (label, ranks, part, tool, all allocated here), the shading, depth and dropout into `images`.
void cast_pixels(const RenderView& view, const World& w, RenderedFrame& out, CastImages& images) {
  const CameraIntrinsics& k = view.intrinsics;
  const int width = k.width, height = k.height;
  const Eigen::Matrix3d world_from_camera_r = view.world_from_camera.linear();
  const Light& light = view.capture.light;

  out.label = cv::Mat(height, width, CV_8U, cv::Scalar(0));
  out.part = cv::Mat(height, width, CV_16S, cv::Scalar(-1));
  out.tool = cv::Mat(height, width, CV_16S, cv::Scalar(-1));
  out.ranks.assign(7, cv::Mat());
  for (auto& r : out.ranks) r = cv::Mat(height, width, CV_8U, cv::Scalar(0));
  cv::Mat& colour = images.colour;
  cv::Mat& z_m = images.z_m;
  cv::Mat& drop_p = images.drop_p;
  colour = cv::Mat(height, width, CV_32FC3);
  z_m = cv::Mat(height, width, CV_64F, cv::Scalar(0));
  drop_p = cv::Mat(height, width, CV_32F, cv::Scalar(0));

  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) {
      const Vec3 d_cam((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0);
      const double ray_length = d_cam.norm();
      const Vec3 d = world_from_camera_r * (d_cam / ray_length);
      const Hit hit = cast(w, w.eye, d, u, v);
      if (!hit.material) {  // above the wall: a dim ceiling
        colour.at<cv::Vec3f>(v, u) = cv::Vec3f(0.08f, 0.08f, 0.08f);
        continue;
      }
      z_m.at<double>(v, u) = hit.t / ray_length;
      Vec3 n = hit.normal;
      if (n.dot(d) > 0) n = -n;
      const Vec3 to_eye = -d;

      const Vec3 albedo = surface_albedo(w, hit);
      if (hit.solid < 0) label_tool_pixel(w, hit, u, v, out);

      const Vec3 to_light = light.position - hit.point;
      const double dist2 = to_light.squaredNorm(), dist = std::sqrt(dist2);
      const Vec3 l = to_light / dist;
      const double n_l = n.dot(l);
      double visibility = 0, specular = 0;
      if (n_l > 0) {
        const Vec3 start = hit.point + n * 2e-4;
        visibility = solids_block(w, start, l, dist) ? 0.0 : tools_visibility(w, start, l, dist, light.softness);
        const Vec3 half = (l + to_eye).normalized();
        specular = hit.material->specular * std::pow(std::max(0.0, n.dot(half)), hit.material->shininess);
      }
      const Vec3 irradiance = light.colour * (light.intensity / dist2);
      const Vec3 c = albedo.cwiseProduct(light.ambient + irradiance * (std::max(0.0, n_l) * visibility)) +
                     irradiance * (specular * visibility);
      colour.at<cv::Vec3f>(v, u) = cv::Vec3f(static_cast<float>(c.z()), static_cast<float>(c.y()),
                                             static_cast<float>(c.x()));  // BGR

      if (view.capture.depth_noise)
        drop_p.at<float>(v, u) = kinect_dropout(w, hit, albedo, n, to_eye, specular * visibility);
    }
  }
}

// Colour: exposure, white balance, gamma (from a table: pow per pixel took a third of the shading time), vignetting, then
// optics blur and sensor noise; `colour` (linear, as shaded) is developed in place into 8-bit `bgr`.
void develop_colour(const RenderView& view, cv::RNG& rng, cv::Mat& colour, cv::Mat& bgr) {
  const CameraIntrinsics& k = view.intrinsics;
  const int width = k.width, height = k.height;
  const double vignette = view.capture.depth_noise ? rng.uniform(0.0, 0.25) : 0.0;
  constexpr int kGammaSteps = 4096;
  static const std::vector<float> gamma = [] {
    std::vector<float> table(kGammaSteps + 1);
    // Indexed by sqrt(linear) so that the dark end, where 1/2.2 is steep, is finely sampled.
    for (int i = 0; i <= kGammaSteps; ++i) table[i] = static_cast<float>(255.0 * std::pow(i / double(kGammaSteps), 2 / 2.2));
    return table;
  }();
  for (int v = 0; v < height; ++v) {
    const double dy = (v - k.cy) / width;
    for (int u = 0; u < width; ++u) {
      cv::Vec3f& c = colour.at<cv::Vec3f>(v, u);
      const double dx = (u - k.cx) / width;
      const double gain = view.capture.exposure * (1 - vignette * 4 * (dx * dx + dy * dy));
      for (int ch = 0; ch < 3; ++ch) {
        const double linear = std::clamp(c[ch] * gain * view.capture.white_balance[2 - ch], 0.0, 1.0);
        c[ch] = gamma[static_cast<int>(std::sqrt(linear) * kGammaSteps + 0.5)];
      }
    }
  }
  if (view.capture.blur_sigma > 0) cv::GaussianBlur(colour, colour, cv::Size(0, 0), view.capture.blur_sigma);
  cv::Mat noise(height, width, CV_32FC3);
  rng.fill(noise, cv::RNG::NORMAL, 0, view.capture.noise_sigma);
  colour += noise;
  colour.convertTo(bgr, CV_8UC3);
}

// Depth: Kinect v1's noise (sigma 1.2 mm + 1.9 mm per m^2 beyond 0.4 m, Nguyen et al. 2012) in blocks of 2x2
// pixels, quantised in disparity, and the holes; camera z `z_m` (m) into `depth` (CV_16U, mm, 0 = missing).
void measure_depth(const RenderView& view, cv::RNG& rng, const cv::Mat& z_m, const cv::Mat& drop_p, cv::Mat& depth) {
  const int width = view.intrinsics.width, height = view.intrinsics.height;
  depth = cv::Mat(height, width, CV_16U, cv::Scalar(0));
  cv::Mat block_noise(height / 2 + 1, width / 2 + 1, CV_32F), fine_noise(height, width, CV_32F),
      coin(height, width, CV_32F);
  if (view.capture.depth_noise) {
    rng.fill(block_noise, cv::RNG::NORMAL, 0, 1);
    rng.fill(fine_noise, cv::RNG::NORMAL, 0, 1);
    rng.fill(coin, cv::RNG::UNIFORM, 0, 1);
  }
  const int dead_strip = view.capture.depth_noise ? static_cast<int>(rng.uniform(0, 9)) * width / 640 : 0;
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) {
      double z = z_m.at<double>(v, u);
      if (z <= 0) continue;
      if (view.capture.depth_noise) {
        if (u < dead_strip || z < 0.45 || z > 4.0) continue;
        // Depth edges: the Kinect's correlation window straddles two surfaces and returns nothing.
        double jump = 0;
        for (const auto& [du, dv] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
          const int uu = std::clamp(u + du, 0, width - 1), vv = std::clamp(v + dv, 0, height - 1);
          const double zn = z_m.at<double>(vv, uu);
          jump = std::max(jump, zn <= 0 ? 1.0 : std::abs(zn - z));
        }
        float p = drop_p.at<float>(v, u);
        if (jump > 0.008 + 0.02 * z) p = std::max(p, 0.6f);
        if (coin.at<float>(v, u) < p) continue;
        const double sigma = 0.0012 + 0.0019 * (z - 0.4) * (z - 0.4);
        z += sigma * (0.8 * block_noise.at<float>(v / 2, u / 2) + 0.6 * fine_noise.at<float>(v, u));
        z = 1.0 / (std::round(1.0 / (z * kDisparityStep)) * kDisparityStep);
      }
      depth.at<uint16_t>(v, u) = static_cast<uint16_t>(std::clamp(std::lround(z * 1000), 0L, 65535L));
    }
  }
  if (view.capture.depth_noise) {  // a few dropout blobs (IR interference, absorbent patches)
    const int blobs = static_cast<int>(rng.uniform(0, 4));
    for (int b = 0; b < blobs; ++b)
      cv::circle(depth, cv::Point(rng.uniform(0, width), rng.uniform(0, height)),
                 static_cast<int>(rng.uniform(2, 8) * width / 640.0), cv::Scalar(0), cv::FILLED);
  }
}

}  // namespace

Pose camera_from_tool(const Scene& scene, const FrameState& state) {
  return scene.world_from_camera.inverse() * state.world_from_tool;
}

RenderView scene_view(const Scene& scene, const FrameState& state) {
  RenderView view;
  view.intrinsics = scene.intrinsics;
  view.world_from_camera = scene.world_from_camera;
  for (size_t k = 0; k < scene.solids.size(); ++k) {
    const Solid& s = scene.solids[k];
    view.solids.push_back(
        {&s, (static_cast<int>(k) == scene.turntable ? state.world_from_turntable : Pose::Identity()) * s.pose});
  }
  view.tools.push_back({&scene.tool, state.world_from_tool});
  view.capture = scene.capture;
  return view;
}

RenderedFrame render_frame(const Scene& scene, const FrameState& state, uint64_t seed) {
  return render_view(scene_view(scene, state), seed);
}

RenderedFrame render_view(const RenderView& view, uint64_t seed) {
  const World w = prepare(view);
  RenderedFrame out;
  CastImages cast_images;
  cast_pixels(view, w, out, cast_images);
  cv::RNG rng(seed ^ 0xC0102ull);
  develop_colour(view, rng, cast_images.colour, out.bgr);
  measure_depth(view, rng, cast_images.z_m, cast_images.drop_p, out.depth);
  return out;
}

}  // namespace affctx::sim
