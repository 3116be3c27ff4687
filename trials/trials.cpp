#include "trials/trials.h"

#include <chrono>
#include <stdexcept>

#include "datasets/umd_format.h"
#include "trials/trial_run.h"

namespace affctx::arm {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// FNV-1a of the case's id, mixed with the seed and the trial: every method sees the same scene for a trial.
uint64_t scene_seed(const TrialCase& c, int trial, uint64_t seed) {
  uint64_t h = 1469598103934665603ull;
  for (char ch : c.id()) h = (h ^ static_cast<uint8_t>(ch)) * 1099511628211ull;
  h ^= seed * 0x9E3779B97F4A7C15ull;
  h ^= static_cast<uint64_t>(trial + 1) * 0xC2B2AE3D27D4EB4Full;
  return h ^ (h >> 31);
}

// The UMD categories without `affordance` (the multiple scenario's distractors).
std::vector<std::string> categories_without(int affordance) {
  std::vector<std::string> out;
  for (size_t k = 0; k < datasets::umd_categories().size(); ++k)
    if (datasets::category_attributes(static_cast<int>(k))[static_cast<size_t>(affordance - 1)] == 0)
      out.push_back(datasets::umd_categories()[k].name);
  return out;
}

// The "dissimilar" instance: the same geometry in colours and textures outside the generator's palette for the
// category (saturated, striped), so the detector sees an object unlike any it was trained on.
void recolour(sim::ToolModel& model, Rng& rng) {
  for (auto& part : model.parts) {
    const double hue = rng.uniform(0, 6);
    const int sector = static_cast<int>(hue);
    const double f = hue - sector;
    const double rgb[6][3] = {{1, f, 0}, {1 - f, 1, 0}, {0, 1, f}, {0, 1 - f, 1}, {f, 0, 1}, {1, 0, 1 - f}};
    part.material.albedo = sim::Vec3(rgb[sector][0], rgb[sector][1], rgb[sector][2]) * rng.uniform(0.35, 0.8);
    part.material.texture = sim::Texture::kStripes;
    part.material.texture_strength = rng.uniform(0.4, 0.8);
    part.material.texture_scale = rng.uniform(0.005, 0.015);
    part.material.texture_colour = sim::Vec3::Constant(rng.uniform(0.05, 0.9));
  }
}

}  // namespace

std::string TrialCase::id() const {
  return scenario + "/" + row + (similar.empty() ? "" : similar == "yes" ? "/similar" : "/dissimilar");
}

const std::vector<std::string>& scenario_names() {
  static const std::vector<std::string> names = {"seen", "multiple", "unseen", "task", "pddl"};
  return names;
}

std::vector<TrialCase> trial_cases(const std::string& scenario) {
  if (scenario == "all") {
    std::vector<TrialCase> all;
    for (const auto& s : scenario_names()) {
      const auto cases = trial_cases(s);
      all.insert(all.end(), cases.begin(), cases.end());
    }
    return all;
  }
  struct Row { const char* row; const char* affordance; const char* object; const char* task; };
  const std::vector<Row> six = {{"knife", "grasp", "knife", "grasp"},     {"spoon", "grasp", "spoon", "grasp"},
                                {"mug", "contain", "mug", "contain"},     {"cup", "contain", "cup", "contain"},
                                {"turner", "support", "turner", "support"}, {"shovel", "support", "shovel", "support"}};
  std::vector<TrialCase> out;
  if (scenario == "seen") {
    for (const char* similar : {"yes", "no"})
      for (const Row& r : six) out.push_back({"seen", r.row, similar, r.affordance, r.object, r.task, ""});
  } else if (scenario == "multiple") {
    for (const Row& r : six) out.push_back({"multiple", r.row, "", r.affordance, r.object, r.task, ""});
  } else if (scenario == "unseen") {
    // The paper's unseen rows; its "plate" is a contain row, ours carries support (a flat plate), so it is
    // asked to support.
    const std::vector<Row> rows = {{"screwdriver", "grasp", "screwdriver", "grasp"},
                                   {"juice bottle", "grasp", "bottle", "wrap-grasp"},
                                   {"mouse", "grasp", "computer_mouse", "wrap-grasp"},
                                   {"plate", "contain", "plate", "support"},
                                   {"jar", "contain", "jar", "contain"},
                                   {"can", "contain", "can", "contain"},
                                   {"griddle turner", "support", "griddle_turner", "support"},
                                   {"grill spatula", "support", "grill_spatula", "support"},
                                   {"pie server", "support", "pie_server", "support"}};
    for (const Row& r : rows) out.push_back({"unseen", r.row, "", r.affordance, r.object, r.task, ""});
  } else if (scenario == "task") {
    out.push_back({"task", "hammer", "", "grasp+pound", "hammer", "pound", "peg"});
    out.push_back({"task", "tenderizer", "", "grasp+pound", "tenderizer", "pound", "peg"});
    out.push_back({"task", "knife", "", "grasp+cut", "knife", "cut", "string"});
    out.push_back({"task", "letter opener", "", "grasp+cut", "letter_opener", "cut", "string"});
  } else if (scenario == "pddl") {
    out.push_back({"pddl", "pick knife or spoon into bowl", "", "grasp+contain", "", "bowl", ""});
    out.push_back({"pddl", "select trowel or spoon to scoop beans", "", "grasp+scoop+contain", "", "scoop", "beans"});
    out.push_back({"pddl", "grasp spoon to plate then move to bowl", "", "grasp+contain", "", "plate-bowl", ""});
    out.push_back({"pddl", "place objects into empty containers", "", "grasp+contain", "", "two-containers", ""});
  } else {
    throw std::invalid_argument("trials: unknown scenario '" + scenario + "' (seen, multiple, unseen, task, pddl, all)");
  }
  return out;
}

sim::TabletopScene trial_scene(const TrialCase& c, int trial, uint64_t seed) {
  const uint64_t s = scene_seed(c, trial, seed);
  // A crowded draw can fail to place everything: then the next seed in turn, distractors drawn anew (the scene is
  // still a function of the case, the trial and the seed).
  for (int attempt = 0;; ++attempt) {
    Rng rng(s + static_cast<uint64_t>(attempt));
    sim::TabletopSpec spec;
    spec.camera.elevation_deg = kDefaultElevationDeg;
    spec.camera.distance_m = kDefaultDistance;
    spec.table_half_size = {0.13, 0.22};  // within the arm's comfortable reach from the base 0.5 m behind the centre
    std::vector<std::string> names;
    if (c.scenario == "pddl") {
      if (c.task == "bowl") names = {"knife", "spoon", "bowl"};
      else if (c.task == "scoop") names = {"trowel", "spoon"};
      else if (c.task == "plate-bowl") names = {"spoon", "plate", "bowl"};
      else names = {"spoon", "knife", "bowl", "pot"};
    } else {
      names = {c.object};
      if (c.scenario == "multiple") {
        std::vector<std::string> pool = categories_without(affctx::affordance_id(c.task));
        for (int k = 0; k < 2 && !pool.empty(); ++k) {
          const size_t pick = static_cast<size_t>(rng.uniform_int(0, static_cast<int64_t>(pool.size()) - 1));
          names.push_back(pool[pick]);
          pool.erase(pool.begin() + static_cast<std::ptrdiff_t>(pick));
        }
      }
    }
    if (names.size() > 1) {
      // Several objects stand apart (6 cm between footprints), so that the Franka hand (20 cm wide) can mostly
      // reach between them.
      spec.table_half_size = {0.25, 0.4};
      spec.margin_m = 0.06;
    }
    for (const auto& n : names) spec.objects.push_back({n, std::nullopt});
    if (!c.prop.empty()) spec.props.push_back({c.prop, std::nullopt});
    try {
      sim::TabletopScene scene = sim::make_tabletop(spec, s + static_cast<uint64_t>(attempt));
      if (c.similar == "no") recolour(scene.objects.front().model, rng);
      return scene;
    } catch (const std::runtime_error&) {
      if (attempt == 50) throw;
    }
  }
}

TrialResult run_trial(const TrialCase& c, int trial, const sim::TabletopScene& scene, const sim::TabletopFrame& frame,
                      const TrialMethod& method, const TrialOptions& options) {
  const auto t0 = Clock::now();
  TrialResult r;
  r.c = c;
  r.method = method.name;
  r.trial = trial;
  Rng noise(scene.seed ^ 0x5EEDull);
  r.log = {{"format", "affctx-trial-1"}, {"scenario", c.scenario}, {"row", c.row},      {"similar", c.similar},
           {"object", c.object},         {"task", c.task},         {"method", method.name}, {"trial", trial},
           {"scene_seed", scene.seed}};
  if (c.scenario == "pddl") trial_run::run_compound(r, scene, frame, method, options, noise);
  else trial_run::run_single(r, scene, frame, method, options, noise);
  r.seconds = seconds_since(t0);
  r.log["perception"] = r.perception;
  r.log["plan"] = r.plan;
  r.log["act"] = r.act;
  r.log["failed_stage"] = r.stage;
  r.log["failure"] = r.failure;
  r.log["message"] = r.message;
  r.log["seconds"] = r.seconds;
  return r;
}

}  // namespace affctx::arm