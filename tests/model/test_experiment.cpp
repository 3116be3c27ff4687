// The experiment schema over the config layer: every shipped config reads with no unused key, the ablation configs
// differ only in their two switches, --set and bases resolve as `affctx train` uses them, and the schema's own
// checks (beyond the generic typed getters) name the key, the file and the line.
#include <sstream>

#include <gtest/gtest.h>

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <map>

#include "tests/train/temp_dir.h"
#include "layers/affcontext.h"
#include "model/experiment.h"

namespace affctx::train {
namespace {

namespace fs = std::filesystem;

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

const fs::path kConfigs = AFFCTX_SOURCE_DIR "/configs";

std::vector<fs::path> shipped_configs() {
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(kConfigs))
    if (entry.path().extension() == ".yaml") files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  return files;
}

TEST(Experiment, EveryShippedConfigReadsWithNoUnusedKeyAndRoundTrips) {
  const std::vector<fs::path> files = shipped_configs();
  ASSERT_GE(files.size(), 16u);  // base_paper, base_cpu and seven variants at each scale
  for (const fs::path& file : files) {
    SCOPED_TRACE(file.string());
    Experiment ex;
    ASSERT_NO_THROW(ex = load_experiment(file));  // read_experiment ends with check_unused()
    EXPECT_EQ(ex.name, file.stem().string());
    // The resolved config, written beside a run, reads back to itself: nothing lost, nothing unknown.
    Config again = Config::parse(ex.resolved_yaml, "resolved " + file.filename().string());
    const Experiment reread = read_experiment(again, file);
    EXPECT_EQ(reread.resolved_yaml, ex.resolved_yaml);
  }
}

TEST(Experiment, PaperAndCpuScalesHaveTheIssuesNumbers) {
  const Experiment paper = load_experiment(kConfigs / "affcontext.yaml");
  EXPECT_DOUBLE_EQ(paper.model.backbone_width, 1.0);
  EXPECT_EQ(paper.data.preprocess.shorter_side, 600);
  EXPECT_EQ(paper.model.mask_size(), 244);
  EXPECT_EQ(paper.model.attention_size(), 30);
  EXPECT_DOUBLE_EQ(paper.solver.lr, 0.001);
  EXPECT_DOUBLE_EQ(paper.solver.lr_gamma, 0.1);
  EXPECT_DOUBLE_EQ(paper.solver.lr_step_epochs, 2);
  EXPECT_EQ(paper.solver.epochs, 5);
  EXPECT_DOUBLE_EQ(paper.solver.momentum, 0.9);
  EXPECT_DOUBLE_EQ(paper.solver.weight_decay, 0.0005);
  const std::vector<NameRule> frozen{{"backbone.conv1_*", 0.0}, {"backbone.conv2_*", 0.0}};
  EXPECT_EQ(paper.solver.lr_mult, frozen);
  EXPECT_EQ(paper.data.expected_width, 640);
  EXPECT_EQ(paper.data.expected_height, 480);
  EXPECT_EQ(paper.data.split.name, "category");

  const Experiment cpu = load_experiment(kConfigs / "affcontext_cpu.yaml");
  EXPECT_LT(cpu.model.backbone_width, 1.0);
  EXPECT_LT(cpu.data.preprocess.shorter_side, 600);
  EXPECT_EQ(cpu.model.variant_name(), "AffContext");
  EXPECT_EQ(load_experiment(kConfigs / "obj_wise_cpu.yaml").model.variant_name(), "Obj-wise");
}

TEST(Experiment, TheRealUmdCpuConfigStartsFromImageNetWeightsAtWidthOneWithConv1AndConv2Frozen) {
  const Experiment ex = load_experiment(kConfigs / "affcontext_umd_cpu.yaml");
  EXPECT_DOUBLE_EQ(ex.model.backbone_width, 1.0);
  EXPECT_DOUBLE_EQ(ex.model.input_std, 1.0);  // raw pixel units, as ImageNet weights expect
  EXPECT_EQ(ex.model.norm, "none");
  EXPECT_EQ(ex.model.backbone_pools, 4);
  EXPECT_FALSE(ex.pretrained.empty());
  EXPECT_EQ(ex.model.variant_name(), "AffContext");
  EXPECT_DOUBLE_EQ(ex.solver.lr, 0.001);      // the paper's, not the from-scratch CPU configs' 0.01
  const std::vector<NameRule> frozen{{"backbone.conv1_*", 0.0}, {"backbone.conv2_*", 0.0}};
  EXPECT_EQ(ex.solver.lr_mult, frozen);
  EXPECT_EQ(ex.data.preprocess.shorter_side, 192);
  EXPECT_EQ(ex.model.mask_size(), 56);
}

// The resolved YAML as a tree, with the two ablation switches taken out.
YAML::Node without_switches(const Experiment& ex) {
  YAML::Node tree = YAML::Load(ex.resolved_yaml);
  EXPECT_TRUE(tree["model"]["attention"].IsDefined());
  EXPECT_TRUE(tree["model"]["attribute"].IsDefined());
  tree["model"].remove("attention");
  tree["model"].remove("attribute");
  tree.remove("output_dir");  // empty in every shipped config, but a per-run value by nature
  return tree;
}

TEST(Experiment, TheFourAblationConfigsDifferOnlyInAttentionAndAttribute) {
  for (const std::string suffix : {"", "_cpu"}) {
    SCOPED_TRACE("scale suffix '" + suffix + "'");
    const std::map<std::string, std::pair<bool, bool>> rows{{"obj_wise", {false, false}},
                                                             {"obj_wise_attribute", {false, true}},
                                                             {"obj_wise_attention", {true, false}},
                                                             {"affcontext", {true, true}}};
    std::string reference;
    for (const auto& [stem, switches] : rows) {
      const Experiment ex = load_experiment(kConfigs / (stem + suffix + ".yaml"));
      EXPECT_EQ(ex.model.attention, switches.first) << stem;
      EXPECT_EQ(ex.model.attribute, switches.second) << stem;
      const std::string rest = YAML::Dump(without_switches(ex));
      if (reference.empty()) {
        reference = rest;
      } else {
        EXPECT_EQ(rest, reference) << stem << suffix << " differs from the other ablation rows in more than the switches";
      }
    }
  }
}

TEST(Experiment, TheAffNetConfigsAreObjWiseWithClassesOnTheInstanceSplit) {
  for (const std::string suffix : {"", "_cpu"}) {
    SCOPED_TRACE("scale suffix '" + suffix + "'");
    const Experiment affnet = load_experiment(kConfigs / ("affnet" + suffix + ".yaml"));
    const Experiment obj_wise = load_experiment(kConfigs / ("obj_wise" + suffix + ".yaml"));
    EXPECT_EQ(affnet.model.detector, "classes");
    EXPECT_EQ(obj_wise.model.detector, "objectness");
    EXPECT_EQ(affnet.model.variant_name(), "AffNet");
    EXPECT_EQ(affnet.data.split.name, "instance");
    YAML::Node a = YAML::Load(affnet.resolved_yaml), b = YAML::Load(obj_wise.resolved_yaml);
    for (YAML::Node* tree : {&a, &b}) {
      (*tree)["model"].remove("detector");
      (*tree)["data"].remove("split");
    }
    EXPECT_EQ(YAML::Dump(a), YAML::Dump(b)) << "AffNet is Obj-wise with classes on the instance split";
  }
}

TEST(Experiment, SetOverridesAsAffctxTrainPassesThem) {
  // `affctx train --config C --out DIR --set solver.lr=0.0005` loads C with {"solver.lr=0.0005", "output_dir=DIR"}.
  const Experiment ex =
      load_experiment(kConfigs / "affcontext_cpu.yaml", {"solver.lr=0.0005", "seed=9", "output_dir=/tmp/run_x"});
  EXPECT_DOUBLE_EQ(ex.solver.lr, 0.0005);
  EXPECT_EQ(ex.seed, 9u);
  EXPECT_EQ(ex.output_dir, fs::path("/tmp/run_x"));
  // base_cpu.yaml overrides base_paper.yaml; affcontext_cpu.yaml keeps both unless it says otherwise.
  EXPECT_DOUBLE_EQ(ex.model.backbone_width, 0.125);     // base_cpu
  EXPECT_DOUBLE_EQ(ex.solver.momentum, 0.9);            // base_paper
  EXPECT_DOUBLE_EQ(ex.solver.clip_grad_norm, 20);       // base_cpu
  const std::vector<NameRule> unfrozen{{"backbone.conv1_*", 1.0}, {"backbone.conv2_*", 1.0}};
  EXPECT_EQ(ex.solver.lr_mult, unfrozen);               // base_cpu's map merged over base_paper's
  // The resolved config carries the overrides, so the run folder's config.yaml reproduces the run.
  const YAML::Node resolved = YAML::Load(ex.resolved_yaml);
  EXPECT_DOUBLE_EQ(resolved["solver"]["lr"].as<double>(), 0.0005);
  EXPECT_EQ(resolved["output_dir"].as<std::string>(), "/tmp/run_x");
  EXPECT_EQ(resolved["seed"].as<int>(), 9);

  // Without --out the output folder is runs/<config name>.
  EXPECT_EQ(load_experiment(kConfigs / "obj_wise_cpu.yaml").output_dir, fs::path("runs") / "obj_wise_cpu");
  // An override of an unknown key is reported like a typo in a file.
  const std::string typo =
      error_of<ConfigError>([] { load_experiment(kConfigs / "affcontext_cpu.yaml", {"solver.lrr=0.1"}); });
  EXPECT_TRUE(contains(typo, "solver.lrr")) << typo;
  EXPECT_TRUE(contains(typo, "--set solver.lrr=0.1")) << typo;
}

TEST(Experiment, OutputDirAndLrMultOverridesFromAFileOverABase) {
  TempDir dir;
  write_text(dir / "mine.yaml", "base: " + (kConfigs / "affcontext_cpu.yaml").string() +
                                    "\nsolver:\n  lr: 0.002\n  lr_mult:\n    backbone.conv1_1: 0\n"
                                    "output_dir: " + (dir / "out").string() + "\n");
  const Experiment ex = load_experiment(dir / "mine.yaml", {"solver.lr_mult.backbone.conv2_*=0.5"});
  EXPECT_DOUBLE_EQ(ex.solver.lr, 0.002);
  // base_cpu's two rules, the file's new one, the override of base_cpu's second.
  const std::vector<NameRule> mult{{"backbone.conv1_*", 1.0}, {"backbone.conv2_*", 0.5}, {"backbone.conv1_1", 0.0}};
  EXPECT_EQ(ex.solver.lr_mult, mult);
  EXPECT_EQ(ex.output_dir, dir / "out");
  EXPECT_EQ(ex.name, "mine");
}

// Reads `body` (lines under a base of the CPU AffContext config) from a file named x.yaml and returns the error.
std::string error_reading(const TempDir& dir, const std::string& body) {
  const fs::path file = dir / "x.yaml";
  write_text(file, "base: " + (kConfigs / "affcontext_cpu.yaml").string() + "\n" + body);
  return error_of<ConfigError>([&] { load_experiment(file); });
}

TEST(Experiment, SchemaErrorsNameTheKeyTheFileAndTheLine) {
  TempDir dir;
  const std::string file = (dir / "x.yaml").string();
  struct Case {
    std::string body, key, why;
    int line;
  };
  const std::vector<Case> cases{
      // unknown keys (typos), at any depth
      {"model:\n  atention: true\n", "model.atention", "never read", 3},
      {"solvr:\n  lr: 0.1\n", "solvr.lr", "never read", 3},
      // wrong types
      {"solver:\n  lr: fast\n", "solver.lr", "expected a number", 3},
      {"model:\n  attention: maybe\n", "model.attention", "expected", 3},
      {"model:\n  fc_dim: 32.5\n", "model.fc_dim", "expected", 3},
      {"model:\n  deconv1: 4\n", "model.deconv1", "expected", 3},
      // out of range
      {"model:\n  backbone_width: 0\n", "model.backbone_width", "out of range", 3},
      {"solver:\n  momentum: 1.5\n", "solver.momentum", "out of range", 3},
      {"solver:\n  lr: 0\n", "solver.lr", "must be > 0", 3},
      {"solver:\n  lr_mult:\n    backbone.conv1_1: -1\n", "solver.lr_mult.backbone.conv1_1", "out of range", 4},
      {"checkpoint:\n  keep_last: 0\n", "checkpoint.keep_last", "out of range", 3},
      {"seed: -1\n", "seed", "out of range", 2},
      {"data:\n  table_max_height_mm: 0\n", "data.table_max_height_mm", "out of range", 3},
      {"model:\n  test_flip: 2\n", "model.test_flip", "expected", 3},
      // bad choices
      {"model:\n  mask_loss: bce\n", "model.mask_loss", "not one of", 3},
      {"model:\n  detector: foo\n", "model.detector", "not one of", 3},
      {"data:\n  split: random\n", "data.split", "not one of", 3},
      {"data:\n  depth_mode: log\n", "data.depth_mode", "not one of", 3},
      {"data:\n  kind: coco\n", "data.kind", "not one of", 3},
      {"model:\n  mask_outside_box: zero\n", "model.mask_outside_box", "not one of", 3},
      {"model:\n  attention_softmax: j\n", "model.attention_softmax", "not one of", 3},
      {"eval:\n  side: val\n", "eval.side", "not one of", 3},
      // the schema's own structured checks
      {"model:\n  deconv2: [4, 2]\n", "model.deconv2", "[kernel, stride, pad]", 3},
      {"model:\n  deconv3: [4, 0, 1]\n", "model.deconv3", "[kernel, stride, pad]", 3},
      {"model:\n  deconv1: [4, 2, -1]\n", "model.deconv1", "[kernel, stride, pad]", 3},
      {"data:\n  depth_range_mm: [1500, 300]\n", "data.depth_range_mm", "near < far", 3},
      {"data:\n  depth_range_mm: [300]\n", "data.depth_range_mm", "near < far", 3},
      {"data:\n  frame_size: [640]\n", "data.frame_size", "[width, height]", 3},
      {"data:\n  frame_size: [640, 0]\n", "data.frame_size", "[width, height]", 3},
      {"data:\n  intrinsics: [525, 525, 319.5]\n", "data.intrinsics", "[fx, fy, cx, cy]", 3},
      {"data:\n  intrinsics: [0, 525, 319.5, 239.5]\n", "data.intrinsics", "fx, fy > 0", 3},
      {"data:\n  intrinsics: [525, 525, 700, 239.5]\n", "data.intrinsics", "0 <= cx <= 640", 3},
      {"data:\n  intrinsics: [525, 525, 319.5, -1]\n", "data.intrinsics", "0 <= cy <= 480", 3},
      {"data:\n  frame_size: [160, 120]\n  intrinsics: [525, 525, 319.5, 239.5]\n", "data.intrinsics",
       "0 <= cx <= 160", 4},
      {"data:\n  scale_jitter: [1.2, 0.8]\n", "data.scale_jitter", "0.25 <= lo <= hi <= 4", 3},
      {"data:\n  scale_jitter: [0.1, 1]\n", "data.scale_jitter", "0.25 <= lo <= hi <= 4", 3},
      // the model's ranges (AffContextConfig::visit_settings) and consistency checks (validate), pointed at the
      // line that set the value
      {"model:\n  roi_fg_fraction: 0\n", "model.roi_fg_fraction", "out of range [0.001, 1]", 3},
      {"model:\n  deconv1: [1, 1, 5]\n", "model.deconv1", "empty mask", 3},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.body);
    const std::string error = error_reading(dir, c.body);
    EXPECT_TRUE(contains(error, c.key)) << error;
    EXPECT_TRUE(contains(error, c.why)) << error;
    EXPECT_TRUE(contains(error, file + ":" + std::to_string(c.line))) << error;
  }
}

// One home for the model's ranges: the config reader and AffContextConfig::validate (a config built in code) take
// them from the same list, so a value one accepts the other accepts.
TEST(Experiment, ModelRangesAreTheReadersAndValidatesAlike) {
  struct Case {
    std::string key;
    double bad, good;
  };
  const std::vector<Case> cases = {{"backbone_width", 0.005, 0.01}, {"backbone_width", 4.5, 4.0},
                                   {"dropout", 0.995, 0.99},        {"dropout", -0.1, 0.0},
                                   {"roi_fg_fraction", 0.0, 0.001}, {"input_std", 0.0, 1e-6}};
  for (const Case& c : cases) {
    SCOPED_TRACE(c.key);
    const auto set = [&](double v) {
      AffContextConfig m;
      if (c.key == "backbone_width") m.backbone_width = v;
      if (c.key == "dropout") m.dropout = v;
      if (c.key == "roi_fg_fraction") m.roi_fg_fraction = v;
      if (c.key == "input_std") m.input_std = v;
      return m;
    };
    const auto read = [&](double v) {
      std::ostringstream value;
      value << "model." << c.key << "=" << v;
      return load_experiment(kConfigs / "affcontext_cpu.yaml", {value.str()});
    };
    EXPECT_THROW(set(c.bad).validate(), std::invalid_argument);
    EXPECT_THROW(read(c.bad), ConfigError);
    EXPECT_NO_THROW(set(c.good).validate());
    EXPECT_NO_THROW(read(c.good));
  }
  AffContextConfig wrong;
  wrong.detector = "boxes";
  try {
    wrong.validate();
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_TRUE(contains(e.what(), "model.detector: expected one of 'objectness', 'classes', got 'boxes'")) << e.what();
  }
}

TEST(Experiment, IntrinsicsDefaultToTheKinectsScaledToTheFrameSize) {
  const CameraIntrinsics kinect =
      load_experiment(kConfigs / "affcontext_cpu.yaml").data.preprocess.intrinsics;
  EXPECT_DOUBLE_EQ(kinect.fx, 525);
  EXPECT_DOUBLE_EQ(kinect.fy, 525);
  EXPECT_DOUBLE_EQ(kinect.cx, 319.5);
  EXPECT_DOUBLE_EQ(kinect.cy, 239.5);
  // A 160x120 synthetic frame is the 640x480 view at a quarter: pixel centres stay centres.
  const CameraIntrinsics quarter =
      load_experiment(kConfigs / "affcontext_cpu.yaml", {"data.frame_size=[160, 120]"}).data.preprocess.intrinsics;
  EXPECT_DOUBLE_EQ(quarter.fx, 131.25);
  EXPECT_DOUBLE_EQ(quarter.fy, 131.25);
  EXPECT_DOUBLE_EQ(quarter.cx, 79.5);
  EXPECT_DOUBLE_EQ(quarter.cy, 59.5);
  const CameraIntrinsics given =
      load_experiment(kConfigs / "affcontext_cpu.yaml", {"data.intrinsics=[570.3, 570.4, 320, 240]"})
          .data.preprocess.intrinsics;
  EXPECT_DOUBLE_EQ(given.fx, 570.3);
  EXPECT_DOUBLE_EQ(given.fy, 570.4);
  EXPECT_DOUBLE_EQ(given.cx, 320);
  EXPECT_DOUBLE_EQ(given.cy, 240);
}

TEST(Experiment, EveryUnknownKeyIsListedAtOnce) {
  TempDir dir;
  const std::string error = error_reading(dir, "model:\n  atention: true\n  fc_dims: 3\nsolver:\n  lrr: 1\n");
  const std::string file = (dir / "x.yaml").string();
  EXPECT_TRUE(contains(error, "3 config key(s)")) << error;
  EXPECT_TRUE(contains(error, "model.atention (" + file + ":3)") || contains(error, file + ":3")) << error;
  EXPECT_TRUE(contains(error, file + ":4")) << error;
  EXPECT_TRUE(contains(error, file + ":6")) << error;
}

TEST(Experiment, MissingDataRootIsAnErrorNamingTheKey) {
  TempDir dir;
  write_text(dir / "bare.yaml", "model:\n  fc_dim: 32\n");
  const std::string error = error_of<ConfigError>([&] { load_experiment(dir / "bare.yaml"); });
  EXPECT_TRUE(contains(error, "data.root")) << error;
}

TEST(Experiment, ParameterRulesGiveBiasesTwiceTheirGroupsRateAndNoDecay) {
  SolverSpec solver;
  solver.bias_lr_mult = 2;
  solver.lr_mult = {{"backbone.conv1_*", 0.0}, {"mask", 0.5}};
  solver.decay_mult = {{"detection.fc6.bias", 1.0}};
  Variable w(Tensor({2}), true), b(Tensor({2}), true);
  const std::vector<NamedParameter> params{{"backbone.conv1_1.weight", w}, {"backbone.conv1_1.bias", b},
                                           {"backbone.conv10_1.weight", w}, {"mask.conv1.bias", b},
                                           {"rpn.conv.bias", b},           {"detection.fc6.bias", b}};
  const std::vector<ParamGroupRule> rules = parameter_rules(solver, params);
  ASSERT_EQ(rules.size(), params.size());  // one exact rule per parameter, in order
  auto rule_of = [&](const std::string& name) {
    for (const ParamGroupRule& r : rules)
      if (r.prefix == name) return r;
    ADD_FAILURE() << "no rule for " << name;
    return ParamGroupRule{};
  };
  EXPECT_FLOAT_EQ(rule_of("backbone.conv1_1.weight").lr_mult, 0.0f);
  EXPECT_FLOAT_EQ(rule_of("backbone.conv1_1.weight").decay_mult, 1.0f);
  EXPECT_FLOAT_EQ(rule_of("backbone.conv1_1.bias").lr_mult, 0.0f);  // frozen stays frozen
  EXPECT_FLOAT_EQ(rule_of("backbone.conv10_1.weight").lr_mult, 1.0f);  // `_` is literal: conv10_1 is not conv1_*
  EXPECT_FLOAT_EQ(rule_of("mask.conv1.bias").lr_mult, 1.0f);
  EXPECT_FLOAT_EQ(rule_of("mask.conv1.bias").decay_mult, 0.0f);
  EXPECT_FLOAT_EQ(rule_of("rpn.conv.bias").lr_mult, 2.0f);
  EXPECT_FLOAT_EQ(rule_of("detection.fc6.bias").decay_mult, 1.0f);  // the public code's decay on the fc biases
  EXPECT_EQ(frozen_parameters(solver, params),
            (std::vector<std::string>{"backbone.conv1_1.weight", "backbone.conv1_1.bias"}));
}

TEST(Experiment, AnLrMultRuleThatMatchesNothingIsAnErrorNamingTheRuleTheFileAndTheLine) {
  TempDir dir;
  const fs::path file = dir / "x.yaml";
  // The paper configs' old rule: no parameter has a component "conv1", so it froze nothing, silently.
  write_text(file, "base: " + (kConfigs / "affcontext_cpu.yaml").string() +
                       "\nsolver:\n  lr_mult:\n    backbone.conv1: 0\n");
  const Experiment ex = load_experiment(file);  // the schema is fine; the rule is checked against the network
  Rng rng(1);
  const AffContext model(ex.model, rng);
  const std::string error = error_of<ConfigError>([&] { parameter_rules(ex.solver, model.named_parameters()); });
  EXPECT_TRUE(contains(error, "solver.lr_mult.backbone.conv1")) << error;
  EXPECT_TRUE(contains(error, file.string() + ":4")) << error;
  EXPECT_TRUE(contains(error, "matches no parameter")) << error;
  EXPECT_TRUE(contains(error, "backbone.conv1_1.weight")) << error;  // shows what the names look like

  write_text(file, "base: " + (kConfigs / "affcontext_cpu.yaml").string() +
                       "\nsolver:\n  decay_mult:\n    detection.fc8.bias: 1\n");
  const Experiment ex2 = load_experiment(file);
  const std::string error2 = error_of<ConfigError>([&] { parameter_rules(ex2.solver, model.named_parameters()); });
  EXPECT_TRUE(contains(error2, "solver.decay_mult.detection.fc8.bias")) << error2;
  EXPECT_TRUE(contains(error2, file.string() + ":4")) << error2;
}

}  // namespace
}  // namespace affctx::train
