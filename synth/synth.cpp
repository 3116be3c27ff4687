#include "synth/synth.h"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <memory>
#include <sstream>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

#include "core/atomic_file.h"
#include "core/progress.h"
#include "datasets/contact_sheet.h"
#include "datasets/provenance.h"
#include "synth/synth_3d.h"
#include "synth/synth_seed.h"
#include "datasets/umd_format.h"

namespace affctx::datasets {

namespace {

namespace fs = std::filesystem;
constexpr float kPi = 3.14159265358979f;
constexpr float kMmPerDesignPixel = 1.36f;  // a 57 degree field of view, 640 px wide, at about 0.8 m

// The working images of one render, kept per thread: allocating them afresh for every frame made page faults
// the largest cost of generating a dataset (perf: about a fifth of the time).
struct RenderScratch {
  cv::Mat height_mm, part_index, coarse, grain_noise, fine_noise, colour, sensor, depth_mm, depth_noise, missing,
      dropout;
};

// Smooth noise in [-1, 1] over `size` (a view into `out`): a coarse random grid, bicubically enlarged.
cv::Mat smooth_noise(cv::RNG& rng, cv::Size size, int cell, cv::Mat& coarse, cv::Mat& out) {
  coarse.create(std::max(2, size.height / cell + 2), std::max(2, size.width / cell + 2), CV_32F);
  rng.fill(coarse, cv::RNG::UNIFORM, -1.f, 1.f);
  cv::resize(coarse, out, cv::Size(coarse.cols * cell, coarse.rows * cell), 0, 0, cv::INTER_CUBIC);
  return out(cv::Rect(0, 0, size.width, size.height));
}

// What the scene of a tool keeps over its frames: the table and where the turntable sits.
struct Scene {
  cv::Vec3f table_colour;
  float grain_frequency, grain_angle, table_texture;
  float centre_x, centre_y;  // turntable centre, design pixels
  float start_angle, turn;   // rotation at frame 1 and over all frames
  float table_depth_mm, tilt_mm_per_px, side_mm_per_px;
  float foreshortening;  // the table seen at an angle: object y shrinks by this
};

Scene make_scene(Rng& rng) {
  static const cv::Vec3f tables[] = {{110, 150, 190}, {80, 110, 150}, {170, 175, 180}, {200, 205, 210},
                                     {90, 100, 110},  {140, 170, 200}};
  Scene s;
  s.table_colour = tables[rng.next() % 6];
  s.grain_frequency = static_cast<float>(rng.uniform(0.05, 0.15));
  s.grain_angle = static_cast<float>(rng.uniform(0, kPi));
  s.table_texture = static_cast<float>(rng.uniform(0.05, 0.14));
  s.centre_x = 320 + static_cast<float>(rng.uniform(-20, 20));
  s.centre_y = 240 + static_cast<float>(rng.uniform(-15, 15));
  s.start_angle = static_cast<float>(rng.uniform(0, 2 * kPi));
  s.turn = static_cast<float>(rng.uniform(1.5 * kPi, 2 * kPi)) * (rng.bernoulli(0.5) ? 1.f : -1.f);
  s.table_depth_mm = static_cast<float>(rng.uniform(720, 900));
  s.tilt_mm_per_px = static_cast<float>(rng.uniform(0.3, 0.7));
  s.side_mm_per_px = static_cast<float>(rng.uniform(-0.05, 0.05));
  s.foreshortening = static_cast<float>(rng.uniform(0.8, 0.92));
  return s;
}

// How the tool lies in this frame.
struct ToolPose {
  float s;             // design pixels (a 640x480 frame) to this frame's pixels
  float fit;           // shrinks a tool too wide for the turntable
  float cos_t, sin_t;  // the turntable's angle in this frame
  float cx, cy;        // the turntable's centre, jittered, this frame's pixels
};

// Geometry: the height above the table (mm) and which part covers each pixel (-1: the table), into
// scratch.height_mm and scratch.part_index. Returns the window of pixels the tool may cover; outside it both stay
// at their table values.
cv::Rect rasterise_parts(const Tool& tool, const Scene& scene, const ToolPose& pose, int width, int height,
                         RenderScratch& scratch) {
  const float s = pose.s, fit = pose.fit, cos_t = pose.cos_t, sin_t = pose.sin_t, cx = pose.cx, cy = pose.cy;
  cv::Mat& height_mm = scratch.height_mm;
  cv::Mat& part_index = scratch.part_index;
  height_mm.create(height, width, CV_32F);
  height_mm.setTo(0);
  part_index.create(height, width, CV_16S);
  part_index.setTo(-1);
  const float reach = (tool.radius * fit + 8) * s;
  const int y0 = std::max(0, static_cast<int>(cy - reach)), y1 = std::min(height, static_cast<int>(cy + reach) + 1);
  const int x0 = std::max(0, static_cast<int>(cx - reach)), x1 = std::min(width, static_cast<int>(cx + reach) + 1);
  // Each part's placement, precomputed: the per-pixel work is then a rotation and a shape test.
  struct Placed {
    float cx, cy, c, s, extent2;
  };
  std::vector<Placed> placed;
  for (const Part& p : tool.parts) {
    const float extent = part_extent(p) + 1.f;
    placed.push_back({p.cx, p.cy, std::cos(p.angle), std::sin(p.angle), extent * extent});
  }
  for (int y = y0; y < y1; ++y) {
    for (int x = x0; x < x1; ++x) {
      const float px = ((x + 0.5f) - cx) / s, py = ((y + 0.5f) - cy) / s / scene.foreshortening;
      // Turn the point back by the table's angle into object coordinates.
      const float ox = (cos_t * px + sin_t * py) / fit, oy = (-sin_t * px + cos_t * py) / fit;
      for (int k = static_cast<int>(tool.parts.size()) - 1; k >= 0; --k) {
        const Placed& q = placed[k];
        const float dx = ox - q.cx, dy = oy - q.cy;
        if (dx * dx + dy * dy > q.extent2) continue;
        float h;
        if (part_height_local(tool.parts[k], q.c * dx + q.s * dy, -q.s * dx + q.c * dy, &h)) {
          height_mm.at<float>(y, x) = h;
          part_index.at<int16_t>(y, x) = static_cast<int16_t>(k);
          break;
        }
      }
    }
  }
  return cv::Rect(x0, y0, x1 - x0, y1 - y0);
}

// The affordance label and the seven rank maps: each covered pixel takes its part's.
void label_pixels(const Tool& tool, const cv::Mat& part_index, const cv::Rect& window, RawFrame& out) {
  const int height = part_index.rows, width = part_index.cols;
  out.label = cv::Mat(height, width, CV_8U, cv::Scalar(0));
  out.ranks.assign(7, cv::Mat());
  for (auto& rank : out.ranks) rank = cv::Mat(height, width, CV_8U, cv::Scalar(0));
  for (int y = window.y; y < window.y + window.height; ++y) {
    for (int x = window.x; x < window.x + window.width; ++x) {
      const int k = part_index.at<int16_t>(y, x);
      if (k < 0) continue;
      out.label.at<uint8_t>(y, x) = static_cast<uint8_t>(tool.parts[k].affordance);
      for (int a = 0; a < 7; ++a) out.ranks[a].at<uint8_t>(y, x) = tool.parts[k].ranks[a];
    }
  }
}

// Colour: textured table and parts, Lambert shading from the height map with a soft shadow, specular
// highlights on metal, sensor noise; 8-bit BGR into `bgr`.
void shade_colour(const Tool& tool, const Scene& scene, float s, Rng& rng, cv::RNG& pixel_rng, RenderScratch& scratch,
                  cv::Mat& bgr) {
  const cv::Mat& height_mm = scratch.height_mm;
  const cv::Mat& part_index = scratch.part_index;
  const int height = height_mm.rows, width = height_mm.cols;
  const float light_azimuth = static_cast<float>(rng.uniform(0, 2 * kPi));
  const float light_elevation = static_cast<float>(rng.uniform(0.7, 1.2));
  const cv::Vec3f light(std::cos(light_azimuth) * std::cos(light_elevation),
                        std::sin(light_azimuth) * std::cos(light_elevation), std::sin(light_elevation));
  const cv::Vec3f half_vector = cv::normalize(light + cv::Vec3f(0, 0, 1));
  const float exposure = static_cast<float>(rng.uniform(0.85, 1.15));
  const cv::Vec3f tint(static_cast<float>(rng.uniform(0.92, 1.08)), 1.f, static_cast<float>(rng.uniform(0.92, 1.08)));
  const cv::Mat grain_noise = smooth_noise(pixel_rng, {width, height}, std::max(2, static_cast<int>(24 * s)),
                                           scratch.coarse, scratch.grain_noise);
  const cv::Mat fine_noise = smooth_noise(pixel_rng, {width, height}, std::max(2, static_cast<int>(4 * s)),
                                          scratch.coarse, scratch.fine_noise);
  const float shadow_dx = -light[0] / std::max(0.2f, light[2]) * 0.25f * s;
  const float shadow_dy = -light[1] / std::max(0.2f, light[2]) * 0.25f * s;
  const float grain_c = std::cos(scene.grain_angle), grain_s = std::sin(scene.grain_angle);

  cv::Mat& colour = scratch.colour;
  colour.create(height, width, CV_32FC3);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const int k = part_index.at<int16_t>(y, x);
      const float hx = (height_mm.at<float>(y, std::min(width - 1, x + 1)) -
                        height_mm.at<float>(y, std::max(0, x - 1))) * s / 2 / kMmPerDesignPixel;
      const float hy = (height_mm.at<float>(std::min(height - 1, y + 1), x) -
                        height_mm.at<float>(std::max(0, y - 1), x)) * s / 2 / kMmPerDesignPixel;
      const cv::Vec3f normal = cv::normalize(cv::Vec3f(-hx, -hy, 1.f));
      float shade = 0.45f + 0.55f * std::max(0.f, normal.dot(light));
      cv::Vec3f albedo;
      float specular = 0;
      if (k < 0) {
        const float xd = x / s, yd = y / s;
        const float along = grain_c * xd + grain_s * yd;
        const float grain = std::sin(scene.grain_frequency * along + 3.f * grain_noise.at<float>(y, x));
        albedo = scene.table_colour * (1.f + scene.table_texture * (0.7f * grain + 0.6f * fine_noise.at<float>(y, x)));
        // Soft shadow: a point under the object, shifted away from the light, shades the table.
        const int sx = static_cast<int>(x + shadow_dx * 40), sy = static_cast<int>(y + shadow_dy * 40);
        if (sx >= 0 && sy >= 0 && sx < width && sy < height && part_index.at<int16_t>(sy, sx) >= 0) shade *= 0.65f;
      } else {
        const Part& part = tool.parts[k];
        albedo = part.albedo * (1.f + part.texture * fine_noise.at<float>(y, x));
        if (part.shininess > 0) {
          const float n_h = std::max(0.f, normal.dot(half_vector)), n_h3 = n_h * n_h * n_h;
          const float n_h24 = n_h3 * n_h3 * n_h3 * n_h3 * n_h3 * n_h3 * n_h3 * n_h3;
          specular = part.shininess * 90.f * n_h24;
        }
      }
      const cv::Vec3f c = albedo * (shade * exposure);
      colour.at<cv::Vec3f>(y, x) = {c[0] * tint[0] + specular, c[1] * tint[1] + specular, c[2] * tint[2] + specular};
    }
  }
  cv::Mat& sensor = scratch.sensor;
  sensor.create(height, width, CV_32FC3);
  pixel_rng.fill(sensor, cv::RNG::NORMAL, 0.f, 3.f);
  cv::add(colour, sensor, colour);
  colour.convertTo(bgr, CV_8UC3);  // saturates to 0..255
}

// Depth: the tilted table plane minus the heights, Kinect-like noise growing with depth squared, quantised to
// millimetres; missing pixels along depth edges (and the projector's shadow beside raised parts), a few
// dropout blobs, and an invalid strip at the left border as in registered Kinect depth. 16-bit mm into `depth`.
void capture_depth(const Scene& scene, float s, Rng& rng, cv::RNG& pixel_rng, RenderScratch& scratch,
                   cv::Mat& depth) {
  const cv::Mat& height_mm = scratch.height_mm;
  const int height = height_mm.rows, width = height_mm.cols;
  cv::Mat& depth_mm = scratch.depth_mm;
  cv::Mat& depth_noise = scratch.depth_noise;
  depth_mm.create(height, width, CV_32F);
  depth_noise.create(height, width, CV_32F);
  pixel_rng.fill(depth_noise, cv::RNG::NORMAL, 0.f, 1.f);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const float table = scene.table_depth_mm - scene.tilt_mm_per_px * (y / s - 240) +
                          scene.side_mm_per_px * (x / s - 320);
      const float d = table - height_mm.at<float>(y, x);
      const float sigma = 0.5f + 1.8e-6f * d * d;
      depth_mm.at<float>(y, x) = d + sigma * depth_noise.at<float>(y, x);
    }
  }
  cv::Mat& missing = scratch.missing;
  missing.create(height, width, CV_8U);
  missing.setTo(0);
  const int shadow_px = std::max(1, static_cast<int>(std::lround(5 * s)));
  cv::Mat& dropout = scratch.dropout;
  dropout.create(height, width, CV_32F);
  pixel_rng.fill(dropout, cv::RNG::UNIFORM, 0.f, 1.f);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const float here = height_mm.at<float>(y, x);
      const float right = height_mm.at<float>(y, std::min(width - 1, x + shadow_px));
      const float below = height_mm.at<float>(std::min(height - 1, y + 1), x);
      const float left = height_mm.at<float>(y, std::max(0, x - 1));
      const bool edge = std::abs(below - here) > 12.f || std::abs(left - here) > 12.f;
      const bool projector_shadow = right - here > 20.f;
      if ((edge && dropout.at<float>(y, x) < 0.6f) || (projector_shadow && dropout.at<float>(y, x) < 0.85f))
        missing.at<uint8_t>(y, x) = 1;
    }
  }
  const int blobs = static_cast<int>(rng.uniform_int(0, 3));
  for (int b = 0; b < blobs; ++b) {
    const cv::Point centre(static_cast<int>(rng.uniform(0, width)), static_cast<int>(rng.uniform(0, height)));
    cv::circle(missing, centre, std::max(1, static_cast<int>(rng.uniform(2, 7) * s)), cv::Scalar(1), cv::FILLED);
  }
  const int border = static_cast<int>(std::lround(rng.uniform(0, 10) * s));
  if (border > 0) missing(cv::Rect(0, 0, std::min(border, width), height)).setTo(1);
  depth_mm.setTo(0, missing);
  depth_mm.convertTo(depth, CV_16U);  // rounds to whole millimetres
}
}  // namespace

SynthStyle parse_synth_style(const std::string& text) {
  if (text == "3d") return SynthStyle::k3d;
  if (text == "flat") return SynthStyle::kFlat;
  throw std::invalid_argument("unknown synthetic style '" + text + "' (expected 3d or flat)");
}

const char* synth_style_name(SynthStyle style) { return style == SynthStyle::kFlat ? "flat" : "3d"; }

Tool synth_tool(const std::string& category, int instance, uint64_t seed) {
  Rng rng(mix_seed(seed, category, static_cast<uint64_t>(instance)));
  return build_tool(category, rng);
}

RawFrame render_frame(const Tool& tool, const std::string& tool_name, int frame, int frames_per_tool, uint64_t seed,
                      int width, int height) {
  Rng scene_rng(mix_seed(seed ^ 0x5CE7Eull, tool_name, 0));
  const Scene scene = make_scene(scene_rng);
  Rng rng(mix_seed(seed, tool_name, static_cast<uint64_t>(frame)));
  cv::RNG pixel_rng(rng.next());

  // Design pixels (a 640x480 frame) to this frame's pixels.
  const float s = std::min(width / 640.f, height / 480.f);
  const float fit = std::min(1.f, 205.f / std::max(1.f, tool.radius));
  const float angle = scene.start_angle + scene.turn * (frame - 1) / std::max(1, frames_per_tool);
  const float jx = static_cast<float>(rng.uniform(-4, 4)), jy = static_cast<float>(rng.uniform(-4, 4));
  const ToolPose pose{s, fit, std::cos(angle), std::sin(angle), (scene.centre_x + jx) * s, (scene.centre_y + jy) * s};

  thread_local RenderScratch scratch;
  const cv::Rect window = rasterise_parts(tool, scene, pose, width, height, scratch);
  RawFrame out;
  label_pixels(tool, scratch.part_index, window, out);
  shade_colour(tool, scene, s, rng, pixel_rng, scratch, out.bgr);
  capture_depth(scene, s, rng, pixel_rng, scratch, out.depth);
  return out;
}

RawFrame synth_frame(const SynthOptions& options, const std::string& category, int instance, int frame,
                     std::string* scene_json) {
  const std::string name = ToolName{category, instance}.str();
  if (options.style == SynthStyle::kFlat)
    return render_frame(synth_tool(category, instance, options.seed), name, frame, options.frames_per_tool,
                        options.seed, options.width, options.height);
  const sim::Scene scene = synth_scene(category, instance, options.seed, options.scene, options.width, options.height);
  return render_scene_frame(scene, frame, options.frames_per_tool, options.seed, scene_json);
}

SynthReport synthesize_dataset(const SynthOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  if (options.tools_per_category < 1 || options.frames_per_tool < 1 || options.width < 16 || options.height < 16)
    throw std::runtime_error("synth: need at least 1 tool per category, 1 frame per tool and a 16x16 frame");
  const fs::path root(options.out);
  const fs::path tools_dir = root / kToolsDir;
  if (fs::exists(tools_dir)) {
    if (!options.force)
      throw std::runtime_error("'" + tools_dir.string() + "' already exists; pass --force to replace the dataset");
    fs::remove_all(tools_dir);
  }
  fs::create_directories(tools_dir);

  struct ToolJob {
    std::string name, category;
    int instance;
    Tool tool;         // the flat style's
    sim::Scene scene;  // the 3D style's
  };
  const bool flat = options.style == SynthStyle::kFlat;
  std::vector<ToolJob> tools;
  for (const auto& category : umd_categories())
    for (int instance = 1; instance <= options.tools_per_category; ++instance)
      tools.push_back({ToolName{category.name, instance}.str(), category.name, instance, {}, {}});
  // Building a 3D tool settles it on its support (a local search) and integrates its mass: worth a thread each.
#pragma omp parallel for schedule(dynamic, 1)
  for (size_t t = 0; t < tools.size(); ++t) {
    ToolJob& job = tools[t];
    if (flat)
      job.tool = synth_tool(job.category, job.instance, options.seed);
    else
      job.scene = synth_scene(job.category, job.instance, options.seed, options.scene, options.width, options.height);
  }
  const int n_tools = static_cast<int>(tools.size());
  const int n_frames = n_tools * options.frames_per_tool;
  std::vector<ContactSheetEntry> sheet(n_tools);
  std::string first_error;
  std::unique_ptr<Progress> progress;
  if (options.log) {
    ProgressOptions p;
    p.total_iterations = n_frames;
    p.log_every = 50;
    progress = std::make_unique<Progress>(*options.log, p);
  }
  int frames_done = 0;
  auto last_done = std::chrono::steady_clock::now();

  // One level of threading: OpenCV's own pool inside our frame-parallel loop only oversubscribes the cores.
  const int opencv_threads = cv::getNumThreads();
  cv::setNumThreads(0);
#pragma omp parallel for schedule(dynamic, 1)
  for (int job = 0; job < n_frames; ++job) {
    const int t = job / options.frames_per_tool, frame = job % options.frames_per_tool + 1;
    try {
      const FramePaths paths = frame_paths(root.string(), tools[t].name, frame);
      std::string json;
      RawFrame raw = flat ? render_frame(tools[t].tool, tools[t].name, frame, options.frames_per_tool, options.seed,
                                         options.width, options.height)
                          : render_scene_frame(tools[t].scene, frame, options.frames_per_tool, options.seed,
                                               options.scene_json ? &json : nullptr);
      write_raw_frame(paths, raw, options.mat_version);
      if (!json.empty()) write_file_atomically(scene_json_path(paths), json);
      if (frame == 1) sheet[t] = {tools[t].name, raw.bgr, raw.label};
    } catch (const std::exception& e) {
#pragma omp critical(synth_error)
      if (first_error.empty()) first_error = e.what();
    }
    if (progress) {
      // Whichever thread finishes a frame reports it, with the wall time since the last one: img/s is then the
      // rate of all the threads together.
#pragma omp critical(synth_progress)
      {
        const auto now = std::chrono::steady_clock::now();
        progress->update(++frames_done, {}, std::nan(""), std::chrono::duration<double>(now - last_done).count());
        last_done = now;
      }
    }
  }
  if (progress) progress->finish();
  cv::setNumThreads(opencv_threads);
  if (!first_error.empty()) throw std::runtime_error("synth: " + first_error);

  // Split files: novel instances keep the last instance of every category for test; novel categories are the
  // paper's category lists.
  std::ostringstream instance_split, novel_split, categories;
  const auto& train_categories = paper_train_categories();
  for (const auto& job : tools) {
    const int instance = parse_tool_name(job.name).instance;
    const bool instance_test = options.tools_per_category > 1 && instance == options.tools_per_category;
    instance_split << (instance_test ? 2 : 1) << " " << job.name << "\n";
    const bool category_train =
        std::find(train_categories.begin(), train_categories.end(), job.category) != train_categories.end();
    novel_split << (category_train ? 1 : 2) << " " << job.name << "\n";
  }
  for (const auto& category : umd_categories()) categories << category.name << "\n";
  const auto write_text = [&](const char* name, const std::string& text) {
    write_file_atomically(root / name, text);
  };
  write_text(kInstanceSplitFile, instance_split.str());
  write_text(kNovelSplitFile, novel_split.str());
  write_text(kCategoriesFile, categories.str());
  write_synthetic_marker(root.string(), std::string("style: ") + synth_style_name(options.style) +
                                            ", tools per category: " + std::to_string(options.tools_per_category) +
                                            ", frames per tool: " + std::to_string(options.frames_per_tool) +
                                            ", seed: " + std::to_string(options.seed) + ", size: " +
                                            std::to_string(options.width) + "x" + std::to_string(options.height));

  SynthReport report;
  report.tools = n_tools;
  report.frames = n_frames;
  if (options.contact_sheet) {
    report.contact_sheet = (root / "contact_sheet.png").string();
    write_contact_sheet(report.contact_sheet, sheet, 8, 160);
  }
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return report;
}

}  // namespace affctx::datasets
