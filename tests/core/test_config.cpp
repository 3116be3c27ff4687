// Config: base chains, overrides, --set, typed getters, every error case with file:line, unused keys, and the
// resolved YAML round trip.
#include <gtest/gtest.h>

#include "tests/train/temp_dir.h"
#include "core/config.h"

namespace affctx {
namespace train {
namespace {

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

TEST(Config, TypedGettersReadValues) {
  Config c = Config::parse(
      "solver:\n  lr: 1e-3\n  epochs: 5\n  steps: [2, 4]\n  nesterov: yes\n"
      "data:\n  kind: umd\n  splits: [train, test]\n",
      "x.yaml");
  EXPECT_DOUBLE_EQ(c.get<double>("solver.lr"), 0.001);
  EXPECT_EQ(c.get<int>("solver.epochs"), 5);
  EXPECT_EQ(c.get<int64_t>("solver.epochs"), 5);
  EXPECT_EQ(c.get<std::vector<double>>("solver.steps"), (std::vector<double>{2, 4}));
  EXPECT_EQ(c.get<std::vector<int>>("solver.steps"), (std::vector<int>{2, 4}));
  EXPECT_TRUE(c.get<bool>("solver.nesterov"));
  EXPECT_EQ(c.get<std::string>("data.kind", "umd", std::vector<std::string>{"umd", "synthetic"}), "umd");
  EXPECT_EQ(c.get<std::vector<std::string>>("data.splits"), (std::vector<std::string>{"train", "test"}));
  EXPECT_DOUBLE_EQ(c.get<double>("solver.momentum", 0.9), 0.9);
  EXPECT_TRUE(c.has("solver.lr"));
  EXPECT_FALSE(c.has("solver.gamma"));
  EXPECT_EQ(c.origin("solver.epochs"), "x.yaml:3");
  EXPECT_NO_THROW(c.check_unused());
}

TEST(Config, BaseChainsMergeDeeplyAndResolveRelativeToTheIncludingFile) {
  TempDir dir;
  write_text(dir / "common/root.yaml", "solver:\n  lr: 0.1\n  momentum: 0.9\nseed: 1\n");
  write_text(dir / "common/mid.yaml", "base: root.yaml\nsolver:\n  lr: 0.01\nmodel:\n  width: 1\n");
  write_text(dir / "exp/leaf.yaml", "base: ../common/mid.yaml\nmodel:\n  width: 0.25\n");
  Config c = Config::load(dir / "exp/leaf.yaml");
  EXPECT_DOUBLE_EQ(c.get<double>("solver.lr"), 0.01);
  EXPECT_DOUBLE_EQ(c.get<double>("solver.momentum"), 0.9);
  EXPECT_DOUBLE_EQ(c.get<double>("model.width"), 0.25);
  EXPECT_EQ(c.get<int>("seed"), 1);
  EXPECT_TRUE(contains(c.origin("solver.momentum"), "root.yaml:3"));
  EXPECT_TRUE(contains(c.origin("solver.lr"), "mid.yaml:3"));
  EXPECT_TRUE(contains(c.origin("model.width"), "leaf.yaml:3"));
  EXPECT_FALSE(c.has("base"));
  EXPECT_NO_THROW(c.check_unused());
}

TEST(Config, SetOverridesScalarsListsAndMaps) {
  TempDir dir;
  write_text(dir / "x.yaml", "solver:\n  lr: 0.1\n  lr_mult:\n    backbone.conv1: 0\n");
  Config c = Config::load(dir / "x.yaml", {"solver.lr=0.0005", "solver.steps=[3, 6]", "new.deep.key=hello",
                                           "solver.lr_mult={backbone.conv2: 0.5}",
                                           "solver.lr_mult.backbone.conv1=0.25"});
  EXPECT_DOUBLE_EQ(c.get<double>("solver.lr"), 0.0005);
  EXPECT_EQ(c.origin("solver.lr"), "--set solver.lr=0.0005");
  EXPECT_EQ(c.get<std::vector<int>>("solver.steps"), (std::vector<int>{3, 6}));
  EXPECT_EQ(c.get<std::string>("new.deep.key"), "hello");
  EXPECT_EQ(c.subkeys("solver.lr_mult"), (std::vector<std::string>{"backbone.conv1", "backbone.conv2"}));
  EXPECT_DOUBLE_EQ(c.get<double>("solver.lr_mult.backbone.conv1"), 0.25);  // dotted key found, not split
  EXPECT_DOUBLE_EQ(c.get<double>("solver.lr_mult.backbone.conv2"), 0.5);
  EXPECT_NO_THROW(c.check_unused());
}

TEST(Config, SetErrors) {
  Config c = Config::parse("solver:\n  lr: 0.1\n", "x.yaml");
  EXPECT_TRUE(contains(error_of<ConfigError>([&] { c.set("solver.lr"); }), "expected key=value"));
  EXPECT_TRUE(contains(error_of<ConfigError>([&] { c.set("solver.lr=[1, 2"); }), "malformed YAML value"));
  const std::string through_scalar = error_of<ConfigError>([&] { c.set("solver.lr.x=1"); });
  EXPECT_TRUE(contains(through_scalar, "solver.lr (x.yaml:2)")) << through_scalar;
  EXPECT_TRUE(contains(through_scalar, "not a map")) << through_scalar;
  c.set("solver.lr=fast");
  EXPECT_EQ(error_of<ConfigError>([&] { c.get<double>("solver.lr"); }),
            "--set solver.lr=fast: solver.lr: expected a number, got \"fast\"");
}

TEST(Config, WrongTypeNamesFileLineAndKey) {
  TempDir dir;
  write_text(dir / "x.yaml", "seed: 3\nsolver:\n  momentum: 0.9\n  lr: fast\n  epochs: 2.5\n  steps: [1, b]\n"
                             "  flip: maybe\n  name: {a: 1}\n");
  Config c = Config::load(dir / "x.yaml");
  const std::string file = (dir / "x.yaml").lexically_normal().string();
  EXPECT_EQ(error_of<ConfigError>([&] { c.get<double>("solver.lr", 0.1); }),
            file + ":4: solver.lr: expected a number, got \"fast\"");
  EXPECT_EQ(error_of<ConfigError>([&] { c.get<int>("solver.epochs"); }),
            file + ":5: solver.epochs: expected an integer, got \"2.5\"");
  EXPECT_EQ(error_of<ConfigError>([&] { c.get<std::vector<int>>("solver.steps"); }),
            file + ":6: solver.steps[1]: expected an integer, got \"b\"");
  EXPECT_EQ(error_of<ConfigError>([&] { c.get<bool>("solver.flip"); }),
            file + ":7: solver.flip: expected true or false, got \"maybe\"");
  EXPECT_EQ(error_of<ConfigError>([&] { c.get<std::string>("solver.name"); }),
            file + ":8: solver.name: expected a string, got a map");
  EXPECT_EQ(error_of<ConfigError>([&] { c.get<std::vector<double>>("seed"); }),
            file + ":1: seed: expected a list of numbers, got \"3\"");
  EXPECT_TRUE(contains(error_of<ConfigError>([&] { c.get<double>("solver.gamma"); }),
                       "solver.gamma: required key is missing"));
}

TEST(Config, OutOfRangeAndBadChoice) {
  Config c = Config::parse("solver:\n  lr: 5\n  momentum: 0.9\ndata:\n  kind: coco\n", "x.yaml");
  EXPECT_EQ(error_of<ConfigError>([&] { c.get<double>("solver.lr", 0.001, 0.0, 1.0); }),
            "x.yaml:2: solver.lr: 5 is out of range [0, 1]");
  EXPECT_DOUBLE_EQ(c.get<double>("solver.momentum", 0.0, 0.0, 1.0), 0.9);
  EXPECT_EQ(error_of<ConfigError>(
                [&] { c.get<std::string>("data.kind", "umd", std::vector<std::string>{"umd", "synthetic"}); }),
            "x.yaml:5: data.kind: \"coco\" is not one of: umd, synthetic");
}

TEST(Config, UnusedKeysAreAllListedWithFileAndLine) {
  Config c = Config::parse("solver:\n  lr: 0.1\n  lrr: 0.2\nmodell:\n  width: 1\n  depth: 2\n", "x.yaml");
  c.get<double>("solver.lr");
  const std::string message = error_of<ConfigError>([&] { c.check_unused(); });
  EXPECT_TRUE(contains(message, "3 config key(s)")) << message;
  EXPECT_TRUE(contains(message, "x.yaml:3: solver.lrr")) << message;
  EXPECT_TRUE(contains(message, "x.yaml:5: modell.width")) << message;
  EXPECT_TRUE(contains(message, "x.yaml:6: modell.depth")) << message;
  EXPECT_FALSE(contains(message, "solver.lr\n")) << message;
}

TEST(Config, FileErrors) {
  TempDir dir;
  EXPECT_TRUE(contains(error_of<ConfigError>([&] { Config::load(dir / "none.yaml"); }), "none.yaml: config file not found"));

  write_text(dir / "a.yaml", "base: missing.yaml\nx: 1\n");
  const std::string missing = error_of<ConfigError>([&] { Config::load(dir / "a.yaml"); });
  EXPECT_TRUE(contains(missing, "a.yaml:1: base file not found")) << missing;
  EXPECT_TRUE(contains(missing, "missing.yaml")) << missing;

  write_text(dir / "p.yaml", "base: q.yaml\n");
  write_text(dir / "q.yaml", "base: r.yaml\n");
  write_text(dir / "r.yaml", "base: p.yaml\n");
  const std::string cycle = error_of<ConfigError>([&] { Config::load(dir / "p.yaml"); });
  EXPECT_TRUE(contains(cycle, "base cycle: p.yaml -> q.yaml -> r.yaml -> p.yaml")) << cycle;

  write_text(dir / "bad.yaml", "solver:\n  lr: 0.1\n  steps: [1, 2\nseed: 1\n");
  const std::string malformed = error_of<ConfigError>([&] { Config::load(dir / "bad.yaml"); });
  EXPECT_TRUE(contains(malformed, "bad.yaml:")) << malformed;
  EXPECT_TRUE(contains(malformed, "malformed YAML")) << malformed;

  write_text(dir / "dup.yaml", "seed: 1\nseed: 2\n");
  EXPECT_TRUE(contains(error_of<ConfigError>([&] { Config::load(dir / "dup.yaml"); }), "dup.yaml:2: duplicate key"));
  write_text(dir / "list.yaml", "- 1\n- 2\n");
  EXPECT_TRUE(contains(error_of<ConfigError>([&] { Config::load(dir / "list.yaml"); }), "map of keys"));
}

TEST(Config, MalformedYamlReportsTheLine) {
  const std::string message = error_of<ConfigError>([] { Config::parse("a: 1\nb: [1, 2\nc: 3\n", "m.yaml"); });
  // yaml-cpp reports where it gave up; it must be a line of this file, with the file named.
  EXPECT_TRUE(contains(message, "m.yaml:")) << message;
  EXPECT_FALSE(contains(message, "m.yaml:0")) << message;
}

TEST(Config, ResolvedYamlRoundTripsValuesAndUsedDefaults) {
  TempDir dir;
  write_text(dir / "base.yaml", "solver:\n  lr: 0.1\n  lr_mult:\n    backbone.conv1: 0\n");
  write_text(dir / "x.yaml", "base: base.yaml\nsolver:\n  momentum: 0.95\ndata:\n  name: \"a: b\"\n");
  Config c = Config::load(dir / "x.yaml", {"solver.lr=0.0005"});
  const double lr = c.get<double>("solver.lr");
  const double decay = c.get<double>("solver.weight_decay", 0.0005);  // a default: must appear in the resolved file
  const std::vector<double> sizes = c.get<std::vector<double>>("model.sizes", {600.0, 0.1});
  const std::string name = c.get<std::string>("data.name");
  const std::vector<std::string> groups = c.subkeys("solver.lr_mult");
  const double mult = c.get<double>("solver.lr_mult.backbone.conv1");
  c.get<double>("solver.momentum");
  EXPECT_EQ(c.origin("solver.weight_decay"), "default");

  const std::string resolved = c.resolved_yaml();
  write_text(dir / "resolved.yaml", resolved);
  Config again = Config::load(dir / "resolved.yaml");
  EXPECT_DOUBLE_EQ(again.get<double>("solver.lr"), lr) << resolved;
  EXPECT_DOUBLE_EQ(again.get<double>("solver.weight_decay"), decay) << resolved;
  EXPECT_EQ(again.get<std::vector<double>>("model.sizes"), sizes) << resolved;
  EXPECT_EQ(again.get<std::string>("data.name"), name) << resolved;
  EXPECT_EQ(again.subkeys("solver.lr_mult"), groups) << resolved;
  EXPECT_DOUBLE_EQ(again.get<double>("solver.lr_mult.backbone.conv1"), mult) << resolved;
  EXPECT_DOUBLE_EQ(again.get<double>("solver.momentum"), 0.95) << resolved;
  EXPECT_NO_THROW(again.check_unused());
  EXPECT_EQ(again.resolved_yaml(), resolved);
}

TEST(Config, NullValueTakesTheDefault) {
  Config c = Config::parse("solver:\n  lr:\n", "x.yaml");
  EXPECT_DOUBLE_EQ(c.get<double>("solver.lr", 0.25), 0.25);
  EXPECT_TRUE(contains(c.resolved_yaml(), "0.25"));
  Config required = Config::parse("solver:\n  lr:\n", "x.yaml");
  EXPECT_EQ(error_of<ConfigError>([&] { required.get<double>("solver.lr"); }), "x.yaml:2: solver.lr: a value is required");
}

}  // namespace
}  // namespace train
}  // namespace affctx
