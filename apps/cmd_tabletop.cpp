// `affctx tabletop`: renders one table-top scene of several objects and task props (sim/tabletop.h) as the
// arm's camera sees it, and writes its images and ground truth (sim/tabletop_json.h).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "apps/command.h"
#include "trials/trial_checks.h"
#include "core/atomic_file.h"
#include "datasets/frame_io.h"
#include "eval/prediction_io.h"
#include "sim/tabletop.h"
#include "sim/tabletop_json.h"

namespace {

constexpr double kPi = 3.14159265358979323846;

struct TabletopArgs {
  uint64_t seed = 1;
  std::string objects, props, out = ".", name, size = "640x480", table;
  int random = 0;
  bool unseen = false, exact_depth = false, plain = false, truth = false;
  double elevation = 70, azimuth = 0, distance = 1.0;
};

// The scene's ground truth as a perfect detector would give it: an `affctx infer` folder (one detection per object,
// its box the tight box of its instance pixels, its affordances counted on its own pixels of the true label map) and a
// class-aware detector's JSON (each object's category, the same box, score 1). `affctx plan` and `affctx act` take
// them with --inference and --detections, so the planning and arm chain can be run without a model's errors.
void write_truth(const affctx::sim::TabletopScene& scene, const affctx::sim::TabletopFrame& frame,
                 const std::filesystem::path& dir, const std::string& stem) {
  std::vector<std::string> categories;
  const affctx::train::Prediction truth = affctx::arm::truth_prediction(scene, frame, &categories);
  nlohmann::json classes = nlohmann::json::array();
  for (size_t i = 0; i < truth.objects.size(); ++i)
    classes.push_back({{"class", categories[i]}, {"box", truth.objects[i].box}, {"score", 1.0}});
  const std::string rgb = (dir / (stem + "_rgb.jpg")).string(), depth = (dir / (stem + "_depth.png")).string();
  affctx::eval::write_prediction(dir / (stem + "_truth"), truth, frame.bgr, {rgb, depth, "ground truth"}, false);
  affctx::write_file_atomically(dir / (stem + "_classes.json"), classes.dump(1) + "\n");
}

// "NAME" or "NAME@X:Y:YAW" (metres, degrees) -> the item; the option's name in errors.
affctx::sim::TabletopItem parse_item(const std::string& text, const char* option) {
  affctx::sim::TabletopItem item;
  const size_t at = text.find('@');
  item.name = text.substr(0, at);
  if (at != std::string::npos) {
    double x = 0, y = 0, yaw = 0;
    char tail = 0;
    if (std::sscanf(text.c_str() + at + 1, "%lf:%lf:%lf%c", &x, &y, &yaw, &tail) != 3)
      throw std::runtime_error(std::string(option) + ": a fixed pose is NAME@X:Y:YAW (metres, degrees); got '" + text + "'");
    item.pose = affctx::sim::Vec3(x, y, yaw * kPi / 180);
  }
  if (item.name.empty()) throw std::runtime_error(std::string(option) + ": an empty name in '" + text + "'");
  return item;
}

std::vector<affctx::sim::TabletopItem> parse_list(const std::string& text, const char* option) {
  std::vector<affctx::sim::TabletopItem> items;
  std::stringstream in(text);
  std::string entry;
  while (std::getline(in, entry, ',')) items.push_back(parse_item(entry, option));
  return items;
}

std::string point(const affctx::sim::Vec3& p) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(3) << "(" << p.x() << ", " << p.y() << ", " << p.z() << ")";
  return s.str();
}

affctx::apps::Registration tabletop_command(
    "tabletop", "render a table-top scene of several objects and task props, with its ground truth", [](CLI::App& sub) {
      auto args = std::make_shared<TabletopArgs>();
      sub.add_option("--seed", args->seed, "random seed (same seed and options, same bytes)")->capture_default_str();
      sub.add_option("--objects", args->objects,
                     "objects, comma-separated: UMD categories (knife, bowl, ...) or unseen objects (screwdriver, "
                     "bottle, computer_mouse, plate, jar, can, griddle_turner, grill_spatula, pie_server, "
                     "letter_opener); NAME@X:Y:YAW fixes one's pose (m, m, degrees)");
      sub.add_option("--random", args->random, "this many more objects drawn from the seed")->capture_default_str();
      sub.add_flag("--unseen", args->unseen, "draw the --random objects from the unseen objects, not the UMD categories");
      sub.add_option("--props", args->props, "task props, comma-separated: peg, string, beans (NAME@X:Y:YAW as above)");
      sub.add_option("--out", args->out, "folder to write <name>_rgb.jpg, _depth.png, _label.png, _instance.png, "
                                         "_scene.json")
          ->capture_default_str();
      sub.add_option("--name", args->name, "file name stem (default tabletop_<seed>)");
      sub.add_option("--size", args->size, "image size WxH")->capture_default_str();
      sub.add_option("--table", args->table, "the area objects rest in, XxY metres (default 0.6x0.8)");
      sub.add_option("--elevation", args->elevation, "camera: degrees below the horizontal (90: top-down)")
          ->capture_default_str();
      sub.add_option("--azimuth", args->azimuth, "camera: degrees about z from +x, seen from the table centre")
          ->capture_default_str();
      sub.add_option("--distance", args->distance, "camera: metres to the table centre")->capture_default_str();
      sub.add_flag("--exact-depth", args->exact_depth, "depth without Kinect noise or holes (whole mm)");
      sub.add_flag("--plain", args->plain, "flat colours and a fixed lamp");
      sub.add_flag("--truth", args->truth, "also write the ground truth as detections: <name>_truth/ (an `affctx "
                                           "infer` folder) and <name>_classes.json (class boxes)");
      sub.callback([args] {
        affctx::sim::TabletopSpec spec;
        if (!args->objects.empty()) spec.objects = parse_list(args->objects, "--objects");
        if (!args->props.empty()) spec.props = parse_list(args->props, "--props");
        for (const auto& item : spec.objects)
          if (!affctx::sim::is_tabletop_object(item.name))
            throw std::runtime_error("--objects: unknown object '" + item.name +
                                     "' (a UMD category such as knife, or an unseen object such as screwdriver)");
        const auto& kinds = affctx::sim::prop_kinds();
        for (const auto& item : spec.props)
          if (std::find(kinds.begin(), kinds.end(), item.name) == kinds.end())
            throw std::runtime_error("--props: unknown prop '" + item.name + "' (one of peg, string, beans)");
        if (args->random < 0) throw std::runtime_error("--random must be >= 0; got " + std::to_string(args->random));
        spec.random_objects = args->random;
        spec.random_unseen = args->unseen;
        if (args->unseen && args->random == 0)
          throw std::runtime_error("--unseen draws the --random objects: give --random N too");
        if (spec.objects.empty() && spec.random_objects == 0 && spec.props.empty())
          throw std::runtime_error("nothing to put on the table: give --objects, --random or --props");
        int w = 0, h = 0;
        char tail = 0;
        if (std::sscanf(args->size.c_str(), "%dx%d%c", &w, &h, &tail) != 2 || w <= 0 || h <= 0)
          throw std::runtime_error("--size must be WxH, e.g. 640x480; got '" + args->size + "'");
        spec.camera.intrinsics = spec.camera.intrinsics.resized(w, h);
        if (!args->table.empty()) {
          double tx = 0, ty = 0;
          if (std::sscanf(args->table.c_str(), "%lfx%lf%c", &tx, &ty, &tail) != 2 || !(tx > 0) || !(ty > 0))
            throw std::runtime_error("--table must be XxY metres, e.g. 0.6x0.8; got '" + args->table + "'");
          spec.table_half_size = affctx::sim::Vec2(tx / 2, ty / 2);
        }
        if (!(args->elevation > 0 && args->elevation <= 90))
          throw std::runtime_error("--elevation must be in (0, 90] degrees; got " + std::to_string(args->elevation));
        if (!(args->distance > 0.2 && args->distance < 5))
          throw std::runtime_error("--distance must be in (0.2, 5) metres; got " + std::to_string(args->distance));
        spec.camera.elevation_deg = args->elevation;
        spec.camera.azimuth_deg = args->azimuth;
        spec.camera.distance_m = args->distance;
        spec.depth_noise = !args->exact_depth;
        if (args->plain) spec.textures = spec.random_lighting = false;

        const affctx::sim::TabletopScene scene = affctx::sim::make_tabletop(spec, args->seed);
        const affctx::sim::TabletopFrame frame = affctx::sim::render_tabletop(scene);
        const std::string stem = args->name.empty() ? "tabletop_" + std::to_string(args->seed) : args->name;
        const std::filesystem::path dir(args->out);
        affctx::datasets::write_image_atomically(dir / (stem + "_rgb.jpg"), frame.bgr, {cv::IMWRITE_JPEG_QUALITY, 95});
        affctx::datasets::write_image_atomically(dir / (stem + "_depth.png"), frame.depth);
        affctx::datasets::write_image_atomically(dir / (stem + "_label.png"), frame.label);
        affctx::datasets::write_image_atomically(dir / (stem + "_instance.png"), frame.instance);
        affctx::write_file_atomically(dir / (stem + "_scene.json"), affctx::sim::tabletop_json(scene).dump(1));

        if (args->truth) write_truth(scene, frame, dir, stem);
        for (const auto& o : scene.objects) {
          const double yaw = std::atan2(o.world_from_object.linear()(1, 0), o.world_from_object.linear()(0, 0));
          std::cout << "object " << o.instance << " " << o.name << " (" << o.category << (o.unseen ? ", unseen" : "")
                    << ") at " << point(o.world_from_object.translation()) << " m, yaw " << std::fixed
                    << std::setprecision(1) << yaw * 180 / kPi << " deg\n";
        }
        for (const auto& p : scene.props)
          std::cout << "prop " << p.instance << " " << p.name << " at " << point(p.world_from_prop.translation())
                    << " m, " << affctx::affordance_names()[p.prop.task_affordance] << " target "
                    << point(p.target_world) << " m\n";
        std::cout << "wrote " << (dir / stem).string() << "_{rgb.jpg,depth.png,label.png,instance.png,scene.json} ("
                  << w << "x" << h << ")" << (args->truth ? ", " + stem + "_truth/ and " + stem + "_classes.json" : "")
                  << "\n";
      });
    });

}  // namespace
