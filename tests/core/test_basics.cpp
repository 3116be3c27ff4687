// The small shared basics of core/: the affordance vocabulary, the one quantile rule, table text escaping and the
// YAML field readers' messages.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "core/affordance.h"
#include "core/statistics.h"
#include "core/table_text.h"
#include "core/yaml_fields.h"

namespace affctx {
namespace {

TEST(Affordance, IdsNamesKeysAndColoursAgree) {
  EXPECT_EQ(kNumLabels, kNumAffordances + 1);
  EXPECT_EQ(affordance_names()[kBackground], "background");
  EXPECT_EQ(affordance_names()[kWrapGrasp], "wrap-grasp");
  EXPECT_EQ(affordance_keys()[kWrapGrasp], "wrap_grasp");
  for (int id = 0; id < kNumLabels; ++id) EXPECT_EQ(affordance_id(affordance_names()[id]), id);
  EXPECT_THROW(affordance_id("wrap_grasp"), std::invalid_argument) << "keys are not names";
  EXPECT_EQ(affordance_colours_rgb()[kBackground], (Rgb{0, 0, 0}));
  for (int a = 1; a < kNumLabels; ++a)
    for (int b = a + 1; b < kNumLabels; ++b) EXPECT_NE(affordance_colours_rgb()[a], affordance_colours_rgb()[b]);
}

TEST(Statistics, QuantilesInterpolateLinearlyBetweenOrderStatistics) {
  // numpy.quantile([1, 2, 3, 4, 10], q) with its default (linear) method: 1, 2.6, 3, 7.6, 10.
  const std::vector<double> v = {10, 3, 1, 4, 2};
  EXPECT_DOUBLE_EQ(quantile(v, 0), 1);
  EXPECT_DOUBLE_EQ(quantile(v, 0.4), 2.6);
  EXPECT_DOUBLE_EQ(quantile(v, 0.5), 3);
  EXPECT_DOUBLE_EQ(quantile(v, 0.9), 7.6);
  EXPECT_DOUBLE_EQ(quantile(v, 1), 10);
  EXPECT_DOUBLE_EQ(quantile(v, 7), 10) << "q is clamped to [0, 1]";
  EXPECT_DOUBLE_EQ(median({4, 1, 3, 2}), 2.5) << "the mean of the two middle values";
  EXPECT_DOUBLE_EQ(median({5}), 5);
  EXPECT_TRUE(std::isnan(median({})));
}

TEST(TableText, LatexEscapesEveryCharacterLatexTreatsSpecially) {
  EXPECT_EQ(latex_escape("a_b & c% $5 #1 {x}"), "a\\_b \\& c\\% \\$5 \\#1 \\{x\\}");
  EXPECT_EQ(latex_escape("~^\\"), "\\textasciitilde{}\\textasciicircum{}\\textbackslash{}");
  EXPECT_EQ(latex_escape("AffContext (ours)"), "AffContext (ours)");
  EXPECT_EQ(markdown_escape("a|b\nc"), "a\\|b c");
  EXPECT_EQ(markdown_escape("plain"), "plain");
}

std::string error_of(void (*f)(const YAML::Node&), const std::string& yaml) {
  try {
    f(YAML::Load(yaml));
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  ADD_FAILURE() << "accepted " << yaml;
  return "";
}

TEST(YamlFields, ErrorsNameTheFileTheKeyAndTheLine) {
  const auto read = [](const YAML::Node& root) { yaml_fields::number_in(root["act"]["lift"], "arm.yaml", "act.lift", 0, 1); };
  EXPECT_EQ(error_of(read, "act:\n  lift: 2\n"), "arm.yaml: act.lift: 2 is outside [0, 1] (line 2)");
  EXPECT_EQ(error_of(read, "act:\n  lift: high\n"), "arm.yaml: act.lift: expected a number, got \"high\" (line 2)");
  EXPECT_EQ(error_of(read, "act:\n  lift: .nan\n"), "arm.yaml: act.lift: expected a finite number, got .nan (line 2)");
  const auto keys = [](const YAML::Node& root) {
    yaml_fields::reject_unknown_keys(root["camera"], {"fx", "fy"}, "robot.yaml", "camera");
  };
  EXPECT_EQ(error_of(keys, "camera:\n  fx: 1\n  fz: 2\n"), "robot.yaml: camera.fz: unknown key (known: fx, fy) (line 3)");
  const auto vector = [](const YAML::Node& root) { yaml_fields::vector3(root["p"], "f.yaml", "p"); };
  EXPECT_NE(error_of(vector, "p: [1, 2]\n").find("f.yaml: p: expected a list of 3 numbers"), std::string::npos);
  EXPECT_EQ(yaml_fields::numbers(YAML::Load("[1, 2.5]"), "f", "k", 2), (std::vector<double>{1, 2.5}));
}

TEST(YamlFields, AMissingOrMalformedFileIsNamed) {
  try {
    yaml_fields::load_file("/nonexistent/arm.yaml", "the arm config");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), "/nonexistent/arm.yaml: cannot read the arm config");
  }
}

}  // namespace
}  // namespace affctx
