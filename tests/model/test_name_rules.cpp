// The one matching rule of lr_mult and decay_mult (model/name_rules.h), and what every shipped config's rules touch
// in its real network: the paper configs freeze conv1_1..conv2_2 and nothing else, the from-scratch CPU configs
// freeze nothing, and no rule of any config matches nothing.
#include <gtest/gtest.h>

#include <algorithm>
#include <iostream>

#include "layers/affcontext.h"
#include "tests/train/temp_dir.h"
#include "model/experiment.h"
#include "model/name_rules.h"

namespace affctx::train {
namespace {

namespace fs = std::filesystem;

TEST(NameRules, APatternIsADottedPrefixWithGlobsInsideComponents) {
  EXPECT_TRUE(name_pattern_matches("backbone", "backbone.conv1_1.weight"));
  EXPECT_TRUE(name_pattern_matches("backbone.conv1_1", "backbone.conv1_1.weight"));
  EXPECT_TRUE(name_pattern_matches("backbone.conv1_1.weight", "backbone.conv1_1.weight"));
  EXPECT_TRUE(name_pattern_matches("backbone.conv1_*", "backbone.conv1_2.bias"));
  EXPECT_TRUE(name_pattern_matches("backbone.conv?_1", "backbone.conv3_1.bias"));
  EXPECT_TRUE(name_pattern_matches("*.fc6", "detection.fc6.weight"));
  EXPECT_TRUE(name_pattern_matches("**.bias", "backbone.conv1_1.bias"));
  EXPECT_TRUE(name_pattern_matches("**.bias", "mask.attention.query.bias"));
  EXPECT_TRUE(name_pattern_matches("mask.**.bias", "mask.attention.query.bias"));
  EXPECT_TRUE(name_pattern_matches("**", "anything.at.all"));

  EXPECT_FALSE(name_pattern_matches("backbone.conv1", "backbone.conv1_1.weight"));  // no component "conv1"
  EXPECT_FALSE(name_pattern_matches("backbone.conv1", "backbone.conv10.weight"));
  EXPECT_FALSE(name_pattern_matches("backbone.conv1_*", "backbone.conv10_1.weight"));
  EXPECT_FALSE(name_pattern_matches("backbone.conv1_1.weight.x", "backbone.conv1_1.weight"));
  EXPECT_FALSE(name_pattern_matches("*.fc6", "fc6.weight"));
  EXPECT_FALSE(name_pattern_matches("**.bias", "backbone.conv1_1.weight"));
  EXPECT_FALSE(name_pattern_matches("rpn", "rpnx.conv.weight"));
}

TEST(NameRules, TheMostSpecificRuleDecidesAndATieIsAnError) {
  const std::vector<std::string> names{"backbone.conv1_1.weight", "backbone.conv1_2.weight", "rpn.conv.weight"};
  const std::vector<NameRule> rules{{"backbone", 0.5}, {"backbone.conv1_*", 0.0}, {"backbone.conv1_2", 2.0}};
  EXPECT_EQ(decide_rules(rules, names, "solver.lr_mult"), (std::vector<int>{1, 2, -1}));
  const auto decided = names_decided_by_each_rule(rules, names, "solver.lr_mult");
  EXPECT_TRUE(decided[0].empty());  // matches both, decides neither
  EXPECT_EQ(decided[1], std::vector<std::string>{"backbone.conv1_1.weight"});

  const std::vector<NameRule> tie{{"backbone.conv1_*", 0.0, "a.yaml:3"}, {"backbone.conv?_1", 1.0, "a.yaml:4"}};
  const std::string error = error_of<ConfigError>([&] { decide_rules(tie, names, "solver.lr_mult"); });
  EXPECT_NE(error.find("a.yaml:3"), std::string::npos) << error;
  EXPECT_NE(error.find("a.yaml:4"), std::string::npos) << error;
  EXPECT_NE(error.find("backbone.conv1_1.weight"), std::string::npos) << error;

  const std::vector<NameRule> none{{"backbone.conv1", 0.0, "b.yaml:7"}};
  const std::string nothing = error_of<ConfigError>([&] { decide_rules(none, names, "solver.lr_mult"); });
  EXPECT_NE(nothing.find("b.yaml:7: solver.lr_mult.backbone.conv1: matches no parameter"), std::string::npos)
      << nothing;
}

// Whether a shipped config means to freeze conv1 and conv2: the paper-scale ones (and the real-UMD CPU config,
// which starts from ImageNet weights); the other CPU twins train from scratch, where the first layers must learn.
bool freezes(const std::string& stem) {
  const bool cpu = stem.size() > 4 && stem.compare(stem.size() - 4, 4, "_cpu") == 0;
  return !cpu || stem == "affcontext_umd_cpu";
}

TEST(NameRules, EveryShippedConfigsRulesTouchExactlyConv1AndConv2OfItsRealNetwork) {
  const fs::path configs = AFFCTX_SOURCE_DIR "/configs";
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(configs))
    if (entry.path().extension() == ".yaml") files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  ASSERT_GE(files.size(), 16u);
  const std::vector<std::string> conv1{"backbone.conv1_1.weight", "backbone.conv1_1.bias", "backbone.conv1_2.weight",
                                       "backbone.conv1_2.bias"};
  const std::vector<std::string> conv2{"backbone.conv2_1.weight", "backbone.conv2_1.bias", "backbone.conv2_2.weight",
                                       "backbone.conv2_2.bias"};
  // The names depend on the switches, never on the sizes; building seven paper-scale networks (138 M weights
  // each) would take a minute, so each config's network is built with its widths shrunk, after checking on the
  // paper's AffContext that this leaves every name as it is.
  auto shrunk = [](AffContextConfig c) {
    c.backbone_width = std::min(c.backbone_width, 0.125);
    c.fc_dim = std::min(c.fc_dim, 32);
    c.rpn_channels = std::min(c.rpn_channels, 16);
    c.mask_channels = std::min(c.mask_channels, 16);
    c.mask_fine_channels = std::min(c.mask_fine_channels, 8);
    return c;
  };
  {
    const Experiment paper = load_experiment(configs / "affcontext.yaml");
    Rng rng(1);
    const AffContext full(paper.model, rng);
    const AffContext small(shrunk(paper.model), rng);
    ASSERT_EQ(parameter_names(full.named_parameters()), parameter_names(small.named_parameters()));
    std::cout << "== affcontext.yaml (full size)\n" << describe_parameter_rules(paper.solver, full.named_parameters());
  }
  for (const fs::path& file : files) {
    SCOPED_TRACE(file.string());
    const Experiment ex = load_experiment(file);
    Rng rng(1);
    const AffContext model(shrunk(ex.model), rng);  // the config's own AffContext (switches, norm, Multi)
    const std::vector<NamedParameter> params = model.named_parameters();
    const std::vector<std::string> names = parameter_names(params);
    ASSERT_NO_THROW(parameter_rules(ex.solver, params));  // no rule matches nothing, no tie
    ASSERT_EQ(ex.solver.lr_mult.size(), 2u);
    const auto decided = names_decided_by_each_rule(ex.solver.lr_mult, names, "solver.lr_mult");
    EXPECT_EQ(ex.solver.lr_mult[0].pattern, "backbone.conv1_*");
    EXPECT_EQ(decided[0], conv1);
    EXPECT_EQ(ex.solver.lr_mult[1].pattern, "backbone.conv2_*");
    EXPECT_EQ(decided[1], conv2);
    EXPECT_TRUE(ex.solver.decay_mult.empty());
    std::vector<std::string> expected_frozen;
    if (freezes(file.stem().string())) {
      expected_frozen = conv1;
      expected_frozen.insert(expected_frozen.end(), conv2.begin(), conv2.end());
    }
    EXPECT_EQ(frozen_parameters(ex.solver, params), expected_frozen);
    std::cout << "== " << file.filename().string() << ": " << params.size() << " parameters; lr_mult "
              << ex.solver.lr_mult[0].pattern << " = " << ex.solver.lr_mult[0].value << " and "
              << ex.solver.lr_mult[1].pattern << " = " << ex.solver.lr_mult[1].value << " decide "
              << decided[0].size() + decided[1].size() << "; frozen " << expected_frozen.size() << "\n";
  }
}

}  // namespace
}  // namespace affctx::train
