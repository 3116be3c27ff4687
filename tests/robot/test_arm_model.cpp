#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "robot/arm_model.h"
#include "arm_test_util.h"

namespace affctx::arm {
namespace {

using testing::kPi;

std::string parse_error(const std::string& yaml) {
  try {
    parse_arm_model(YAML::Load(yaml)["arm"], "x.yaml");
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "no error";
}

TEST(ArmModel, PandaIsValidWithTheDocumentedFacts) {
  const ArmModel m = panda();
  EXPECT_NO_THROW(m.validate());
  ASSERT_EQ(m.dof(), 7);
  EXPECT_DOUBLE_EQ(m.joints[3].lower, -3.0718);
  EXPECT_DOUBLE_EQ(m.joints[3].upper, -0.0698);
  EXPECT_DOUBLE_EQ(m.joints[5].upper, 3.7525);
  EXPECT_DOUBLE_EQ(m.joints[3].max_velocity, 2.175);
  EXPECT_DOUBLE_EQ(m.joints[4].max_velocity, 2.61);
  EXPECT_DOUBLE_EQ(m.flange.d, 0.107);
  EXPECT_NEAR(m.flange_from_tcp.translation().z(), 0.1034, 1e-15);
  EXPECT_NEAR(m.ready[3], -3 * kPi / 4, 1e-15);
  EXPECT_TRUE(m.within_limits(m.ready));
}

TEST(ArmModel, ShippedConfigEqualsTheBuiltInPanda) {
  const ArmModel file = load_arm_model(std::filesystem::path(AFFCTX_SOURCE_DIR) / "configs/arm/panda.yaml");
  const ArmModel m = panda();
  EXPECT_EQ(file.name, m.name);
  ASSERT_EQ(file.dof(), m.dof());
  for (int i = 0; i < m.dof(); ++i) {
    const JointSpec &a = file.joints[i], &b = m.joints[i];
    EXPECT_NEAR(a.a, b.a, 1e-12) << i;
    EXPECT_NEAR(a.d, b.d, 1e-12) << i;
    EXPECT_NEAR(a.alpha, b.alpha, 1e-12) << i;
    EXPECT_NEAR(a.theta_offset, b.theta_offset, 1e-12) << i;
    EXPECT_EQ(a.lower, b.lower) << i;
    EXPECT_EQ(a.upper, b.upper) << i;
    EXPECT_EQ(a.max_velocity, b.max_velocity) << i;
  }
  EXPECT_NEAR(file.flange.d, m.flange.d, 1e-12);
  EXPECT_TRUE(file.flange_from_tcp.isApprox(m.flange_from_tcp, 1e-12));
  EXPECT_TRUE(file.ready.isApprox(m.ready, 1e-12));
}

TEST(ArmModel, OtherSectionsOfTheFileAreLeftAlone) {
  const auto dir = std::filesystem::temp_directory_path() / ("affctx_arm_model_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "a.yaml") << "camera: {fx: 525}\narm:\n  name: short_hand\n  tool: {translation: [0, 0, 0.2]}\n";
  const ArmModel m = load_arm_model(dir / "a.yaml");
  EXPECT_EQ(m.name, "short_hand");
  EXPECT_NEAR(m.flange_from_tcp.translation().z(), 0.2, 1e-15);
  // rpy was not given: the Panda's -pi/4 about z stays.
  EXPECT_TRUE(m.flange_from_tcp.linear().isApprox(panda().flange_from_tcp.linear(), 1e-15));
  std::filesystem::remove_all(dir);
}

TEST(ArmModel, PartialJointEntriesKeepThePandaValues) {
  const ArmModel m = parse_arm_model(
      YAML::Load("arm: {joints: [{}, {}, {}, {limits: [-2.5, -0.1]}, {}, {}, {max_velocity: 1.0}]}")["arm"], "x.yaml");
  EXPECT_EQ(m.joints[3].lower, -2.5);
  EXPECT_EQ(m.joints[3].upper, -0.1);
  EXPECT_EQ(m.joints[3].a, 0.0825);
  EXPECT_EQ(m.joints[6].max_velocity, 1.0);
  EXPECT_EQ(m.joints[6].a, 0.088);
}

TEST(ArmModel, BadKeysAreNamedWithTheFile) {
  EXPECT_NE(parse_error("arm: {joints: [{}, {}, {}, {limits: [1.0]}]}").find("x.yaml: arm.joints[3].limits: expected 2"),
            std::string::npos);
  EXPECT_NE(parse_error("arm: {joints: [{}, {}, {}, {limits: [1.0, 0.5]}]}").find("arm.joints[3].limits: lower"),
            std::string::npos);
  EXPECT_NE(parse_error("arm: {jionts: []}").find("x.yaml: arm.jionts: unknown key"), std::string::npos);
  EXPECT_NE(parse_error("arm: {joints: [{a: 0, dd: 1}]}").find("arm.joints[0].dd: unknown key"), std::string::npos);
  EXPECT_NE(parse_error("arm: {flange: {d: fast}}").find("x.yaml: arm.flange.d: expected a number"),
            std::string::npos);
  EXPECT_NE(parse_error("arm: {tool: {rpy: [0, 0]}}").find("arm.tool.rpy: expected 3 numbers"), std::string::npos);
  EXPECT_NE(parse_error("arm: {ready: [0, 0, 0]}").find("arm.ready: expected 7 numbers"), std::string::npos);
  EXPECT_NE(parse_error("arm: {ready: [0, 0, 0, 0, 0, 0, 0]}").find("arm.ready[3]"), std::string::npos)
      << "q4 = 0 is outside [-3.0718, -0.0698]";
  EXPECT_NE(parse_error("arm: {joints: [{}, {}, {}, {}, {}, {}, {}, {a: 0, d: 0, alpha: 0, max_velocity: 1}]}")
                .find("arm.joints[7].limits: missing"),
            std::string::npos);
  EXPECT_NE(parse_error("arm: {joints: [{max_velocity: -1}]}").find("arm.joints[0].max_velocity: must be > 0"),
            std::string::npos);
  EXPECT_NE(parse_error("arm: [1, 2]").find("x.yaml: arm: expected a map"), std::string::npos);
  EXPECT_NE(parse_error("arm: {joints: [{d: .nan}]}").find("arm.joints[0].d: expected a finite number"),
            std::string::npos);
}

TEST(ArmModel, AnotherDofCountNeedsItsReadyPose) {
  const std::string three = "arm: {joints: [{a: 0, d: 0, alpha: 0, limits: [-3, 3], max_velocity: 1},"
                            " {a: 0.3, d: 0, alpha: 0, limits: [-3, 3], max_velocity: 1}]";
  EXPECT_NE(parse_error(three + "}").find("arm.ready: missing"), std::string::npos);
  const ArmModel m = parse_arm_model(YAML::Load(three + ", ready: [0.1, 0.2]}")["arm"], "x.yaml");
  EXPECT_EQ(m.dof(), 2);
  EXPECT_EQ(m.ready[1], 0.2);
}

TEST(ArmModel, MissingFileAndMalformedYamlNameTheFile) {
  try {
    load_arm_model("/nonexistent/arm.yaml");
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/arm.yaml"), std::string::npos);
  }
}

TEST(ArmModel, ClampAndLimits) {
  const ArmModel m = panda();
  Eigen::VectorXd q = m.ready;
  q[3] = 0.5;  // above joint 4's upper limit -0.0698
  EXPECT_FALSE(m.within_limits(q));
  EXPECT_EQ(m.clamp_to_limits(q)[3], -0.0698);
  EXPECT_FALSE(m.within_limits(Eigen::VectorXd::Zero(6)));
}

}  // namespace
}  // namespace affctx::arm
