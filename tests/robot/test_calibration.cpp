#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <random>

#include "robot/calibration.h"
#include "robot/calibration_io.h"
#include "sim/scene_json.h"
#include "robot/kinematics.h"
#include "arm_test_util.h"
#include "tests/run_affctx.h"

namespace affctx::arm {
namespace {

using testing::kDeg;

// A camera 1.3 m up and in front of the arm, looking down at the workspace (turned about 172 degrees from the base
// frame); a marker plate on the hand.
Eigen::Isometry3d top_down_camera() {
  Eigen::Isometry3d x = Eigen::Isometry3d::Identity();
  x.linear() = (Eigen::AngleAxisd(3.0, Eigen::Vector3d::UnitX()) * Eigen::AngleAxisd(0.25, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(0.6, Eigen::Vector3d::UnitZ()))
                   .toRotationMatrix();
  x.translation() = Eigen::Vector3d(0.9, 0.2, 1.3);
  return x;
}

Eigen::Isometry3d true_tcp_from_marker() {
  Eigen::Isometry3d y = Eigen::Isometry3d::Identity();
  y.linear() = Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 1, 0).normalized()).toRotationMatrix();
  y.translation() = Eigen::Vector3d(0.01, 0.04, -0.03);
  return y;
}

struct Simulated {
  Eigen::Isometry3d base_from_camera;  // the truth
  std::vector<Eigen::VectorXd> joints;
  std::vector<CalibrationPair> pairs;
};

// Observations B_i = X^-1 A_i Y, disturbed by `translation_noise` (m, per axis) and `rotation_noise` (rad, per axis).
Simulated simulate(int count, double translation_noise, double rotation_noise, unsigned seed,
                   const Eigen::Isometry3d& x = top_down_camera()) {
  const ArmModel m = panda();
  std::mt19937 rng(seed);
  std::normal_distribution<double> unit(0.0, 1.0);
  const Eigen::Isometry3d y = true_tcp_from_marker();
  Simulated s;
  s.base_from_camera = x;
  for (int i = 0; i < count; ++i) {
    const Eigen::VectorXd q = testing::random_q(m, rng, 0.1);
    CalibrationPair p;
    p.base_from_tcp = forward_kinematics(m, q);
    p.camera_from_marker = x.inverse() * p.base_from_tcp * y;
    const Eigen::Vector3d dr(unit(rng), unit(rng), unit(rng)), dt(unit(rng), unit(rng), unit(rng));
    const Eigen::Vector3d rv = rotation_noise * dr;
    if (rv.norm() > 0) p.camera_from_marker.linear() = p.camera_from_marker.linear() * Eigen::AngleAxisd(rv.norm(), rv.normalized()).toRotationMatrix();
    p.camera_from_marker.translation() += translation_noise * dt;
    s.joints.push_back(q);
    s.pairs.push_back(p);
  }
  return s;
}

struct Errors {
  double camera_mm, camera_deg, marker_mm, marker_deg;
};

Errors errors_of(const CalibrationResult& r, const Simulated& s) {
  const Eigen::Isometry3d x = s.base_from_camera, y = true_tcp_from_marker();
  return {(r.base_from_camera.translation() - x.translation()).norm() * 1e3,
          testing::rotation_angle(r.base_from_camera.linear(), x.linear()) / kDeg,
          (r.tcp_from_marker.translation() - y.translation()).norm() * 1e3,
          testing::rotation_angle(r.tcp_from_marker.linear(), y.linear()) / kDeg};
}

void print(const char* what, const Errors& e) {
  std::cout << what << ": base_from_camera " << e.camera_mm << " mm " << e.camera_deg << " deg, tcp_from_marker "
            << e.marker_mm << " mm " << e.marker_deg << " deg\n";
}

void expect_within(const Errors& e, double mm, double deg) {
  EXPECT_LE(e.camera_mm, mm);
  EXPECT_LE(e.camera_deg, deg);
  EXPECT_LE(e.marker_mm, mm);
  EXPECT_LE(e.marker_deg, deg);
}

TEST(Calibration, ExactPairsAreSolvedExactly) {
  const Simulated s = simulate(10, 0.0, 0.0, 1);
  Eigen::Isometry3d x, y;
  closed_form_eye_to_hand(s.pairs, &x, &y);
  EXPECT_LT((x.matrix() - s.base_from_camera.matrix()).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((y.matrix() - true_tcp_from_marker().matrix()).cwiseAbs().maxCoeff(), 1e-9);
  const CalibrationResult r = calibrate_eye_to_hand(s.pairs);
  expect_within(errors_of(r, s), 1e-6, 1e-6);
  EXPECT_LT(r.translation_mm.max, 1e-6);
  EXPECT_TRUE(r.outliers.empty());
}

TEST(Calibration, RecoveredWithinTwoMillimetresAndAFifthOfADegreeUnderNoise) {
  const Simulated s = simulate(30, 0.001, 0.1 * kDeg, 2);
  const CalibrationResult r = calibrate_eye_to_hand(s.pairs);
  const Errors e = errors_of(r, s);
  print("noise 1 mm / 0.1 deg, 30 pairs, Huber", e);
  expect_within(e, 2.0, 0.2);
  EXPECT_TRUE(r.converged) << r.solver_report;
  // The residuals reflect the noise: a pair disagrees by about sqrt(3) mm (1 mm per axis), not by zero.
  EXPECT_GT(r.translation_mm.median, 0.5);
  EXPECT_LT(r.translation_mm.median, 4.0);
  EXPECT_LE(r.translation_mm.median, r.translation_mm.max);
  EXPECT_EQ(r.translation_errors_mm.size(), 30u);
  EXPECT_TRUE(r.outliers.empty());
}

TEST(Calibration, ConvergesFromIdentity) {
  // The top-down camera is about 172 degrees from the identity start; a camera turned 90 degrees sideways too.
  for (double angle : {0.0, 90.0}) {
    Eigen::Isometry3d camera = top_down_camera();
    if (angle > 0)
      camera.linear() = Eigen::AngleAxisd(angle * kDeg, Eigen::Vector3d(1, 0.3, 0.2).normalized()).toRotationMatrix();
    const Simulated s = simulate(30, 0.001, 0.1 * kDeg, 3, camera);
    CalibrationOptions options;
    options.start = CalibrationStart::identity;
    const Errors e = errors_of(calibrate_eye_to_hand(s.pairs, options), s);
    print(angle > 0 ? "start identity, camera turned 90 deg" : "start identity, top-down camera", e);
    expect_within(e, 2.0, 0.2);
  }
}

TEST(Calibration, RobustToGrossOutliers) {
  Simulated s = simulate(30, 0.001, 0.1 * kDeg, 4);
  // Two pairs where the marker detector went wrong: 6 cm and 10 degrees off.
  for (int i : {5, 17}) {
    s.pairs[i].camera_from_marker.translation() += Eigen::Vector3d(0.05, -0.03, 0.02);
    s.pairs[i].camera_from_marker.linear() =
        s.pairs[i].camera_from_marker.linear() * Eigen::AngleAxisd(10 * kDeg, Eigen::Vector3d::UnitX()).toRotationMatrix();
  }
  for (RobustLoss loss : {RobustLoss::huber, RobustLoss::cauchy}) {
    CalibrationOptions options;
    options.loss = loss;
    const CalibrationResult r = calibrate_eye_to_hand(s.pairs, options);
    const Errors e = errors_of(r, s);
    print(loss == RobustLoss::huber ? "two outliers, Huber" : "two outliers, Cauchy", e);
    expect_within(e, 2.0, 0.2);
    EXPECT_EQ(r.outliers, (std::vector<int>{5, 17}));
    EXPECT_GT(r.translation_mm.max, 30.0);
  }
  // Plain least squares is pulled off by the same two pairs: the robust loss is what saves the estimate.
  CalibrationOptions plain;
  plain.loss = RobustLoss::none;
  const Errors e = errors_of(calibrate_eye_to_hand(s.pairs, plain), s);
  print("two outliers, no robust loss", e);
  EXPECT_TRUE(e.camera_mm > 2.0 || e.camera_deg > 0.2 || e.marker_mm > 2.0 || e.marker_deg > 0.2);
}

TEST(Calibration, TooFewOrDegeneratePairsAreRefused) {
  const Simulated s = simulate(2, 0.0, 0.0, 5);
  EXPECT_THROW(calibrate_eye_to_hand(s.pairs), std::invalid_argument);
  // Only joint 1 moves: every relative rotation is about the base z, the hand rotation is not determined.
  const ArmModel m = panda();
  std::vector<CalibrationPair> pairs;
  for (int i = 0; i < 5; ++i) {
    Eigen::VectorXd q = m.ready;
    q[0] = 0.3 * i;
    CalibrationPair p;
    p.base_from_tcp = forward_kinematics(m, q);
    p.camera_from_marker = top_down_camera().inverse() * p.base_from_tcp * true_tcp_from_marker();
    pairs.push_back(p);
  }
  try {
    calibrate_eye_to_hand(pairs);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("distinct axes"), std::string::npos) << e.what();
  }
}

// ---- the JSON files of `affctx calibrate` ----

class CalibrationFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() / ("affctx_calibration_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name) << text;
    return dir_ / name;
  }
  std::string error_of(const std::string& text) {
    try {
      read_calibration_pairs(write("bad.json", text));
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "no error";
  }
  std::filesystem::path dir_;
};

TEST_F(CalibrationFiles, JointsAndMatricesReadBackToTheSamePairs) {
  const Simulated s = simulate(6, 0.0, 0.0, 6);
  nlohmann::json root;
  for (int i = 0; i < 6; ++i) {
    nlohmann::json pair;
    if (i % 2) {
      pair["joints"] = std::vector<double>(s.joints[i].data(), s.joints[i].data() + 7);
    } else {
      pair["base_from_tcp"] = pose_to_json(s.pairs[i].base_from_tcp);
    }
    // Flat sixteen numbers are accepted too.
    nlohmann::json flat = nlohmann::json::array();
    for (const auto& row : pose_to_json(s.pairs[i].camera_from_marker))
      for (const auto& v : row) flat.push_back(v);
    pair["camera_from_marker"] = flat;
    root["pairs"].push_back(pair);
  }
  root["arm"] = {{"name", "panda_from_json"}};
  const CalibrationInput input = read_calibration_pairs(write("pairs.json", root.dump()));
  EXPECT_EQ(input.arm.name, "panda_from_json");
  ASSERT_EQ(input.pairs.size(), 6u);
  for (int i = 0; i < 6; ++i) {
    EXPECT_LT((input.pairs[i].base_from_tcp.matrix() - s.pairs[i].base_from_tcp.matrix()).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((input.pairs[i].camera_from_marker.matrix() - s.pairs[i].camera_from_marker.matrix()).cwiseAbs().maxCoeff(),
              1e-12);
  }
  // The result file is written (atomically) and parses back with the estimate in it.
  const CalibrationResult r = calibrate_eye_to_hand(input.pairs);
  write_calibration_result(dir_ / "out/result.json", r, {});
  std::ifstream in(dir_ / "out/result.json");
  const nlohmann::json back = nlohmann::json::parse(in);
  const Eigen::Isometry3d x = pose_from_json(back["base_from_camera"]["matrix"], "result");
  EXPECT_TRUE(x.isApprox(r.base_from_camera, 1e-12));
  EXPECT_EQ(back["pairs"].size(), 6u);
  EXPECT_EQ(back["statistics"]["outliers"].size(), 0u);
}

TEST_F(CalibrationFiles, BadFilesNameTheKey) {
  const std::string eye = "[[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]";
  const std::string ok_pair = "{\"base_from_tcp\": " + eye + ", \"camera_from_marker\": " + eye + "}";
  EXPECT_NE(error_of("{\"pairs\": [" + ok_pair + "," + ok_pair + "]}").find("at least 3 pairs, got 2"),
            std::string::npos);
  EXPECT_NE(error_of("{\"pairs\": [" + ok_pair + "," + ok_pair + ", {\"base_from_tcp\": " + eye + "}]}")
                .find("pairs[2]: missing key \"camera_from_marker\""),
            std::string::npos);
  EXPECT_NE(error_of("{\"pairs\": [" + ok_pair + "," + ok_pair +
                     ", {\"joints\": [0, 0, 0], \"camera_from_marker\": " + eye + "}]}")
                .find("pairs[2].joints: expected 7 joint angles"),
            std::string::npos);
  const std::string scaled = "[[2,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]";
  EXPECT_NE(error_of("{\"pairs\": [" + ok_pair + "," + ok_pair + ", {\"base_from_tcp\": " + eye +
                     ", \"camera_from_marker\": " + scaled + "}]}")
                .find("pairs[2].camera_from_marker: not a rigid transform"),
            std::string::npos);
  const std::string mirrored = "[[-1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]";
  EXPECT_NE(error_of("{\"pairs\": [" + ok_pair + "," + ok_pair + ", {\"base_from_tcp\": " + mirrored +
                     ", \"camera_from_marker\": " + eye + "}]}")
                .find("pairs[2].base_from_tcp: not a rigid transform: the rotation part is a reflection"),
            std::string::npos);
  EXPECT_NE(error_of("{\"pairs\": [" + ok_pair + "," + ok_pair + ", {\"base_from_tcp\": [1, 2], \"camera_from_marker\": " +
                     eye + "}]}")
                .find("pairs[2].base_from_tcp: expected a 4x4"),
            std::string::npos);
  EXPECT_NE(error_of("{\"pairs\": [" + ok_pair + "," + ok_pair + ", {\"base_from_tcp\": [[1,0,0,NaN],[0,1,0,0],[0,0,1,0],"
                     "[0,0,0,1]], \"camera_from_marker\": " + eye + "}]}")
                .find("malformed JSON"),
            std::string::npos);
  EXPECT_NE(error_of("{\"pairs\": [" + ok_pair + "," + ok_pair + ", {\"base_from_tcp\": [[1,0,0,\"x\"],[0,1,0,0],[0,0,1,0],"
                     "[0,0,0,1]], \"camera_from_marker\": " + eye + "}]}")
                .find("pairs[2].base_from_tcp[0][3]: expected a number"),
            std::string::npos);
  EXPECT_NE(error_of("{\"pears\": []}").find("pears: unknown key"), std::string::npos);
  EXPECT_NE(error_of("{\"arm\": {\"joints\": [{\"dd\": 1}]}, \"pairs\": []}").find("arm.joints[0].dd: unknown key"),
            std::string::npos);
  EXPECT_NE(error_of("{\"pairs\": [" + ok_pair + "," + ok_pair + ", {\"joints\": [0,0,0,-1,0,1,0], \"base_from_tcp\": " +
                     eye + ", \"camera_from_marker\": " + eye + "}]}")
                .find("exactly one of"),
            std::string::npos);
}

TEST_F(CalibrationFiles, TheCommandRecoversTheCameraAndRefusesABadFile) {
  const Simulated s = simulate(20, 0.001, 0.1 * kDeg, 8);
  nlohmann::json root;
  for (size_t i = 0; i < s.pairs.size(); ++i)
    root["pairs"].push_back({{"joints", std::vector<double>(s.joints[i].data(), s.joints[i].data() + 7)},
                             {"camera_from_marker", pose_to_json(s.pairs[i].camera_from_marker)}});
  const std::filesystem::path pairs = write("pairs.json", root.dump());
  const affctx::testing::Outcome ok =
      affctx::testing::run_affctx("calibrate --pairs " + pairs.string() + " --out " + (dir_ / "result.json").string());
  ASSERT_EQ(ok.exit_code, 0) << ok.output;
  std::ifstream in(dir_ / "result.json");
  const nlohmann::json result = nlohmann::json::parse(in);
  const Eigen::Isometry3d x = pose_from_json(result.at("base_from_camera").at("matrix"), "result");
  EXPECT_LT((x.translation() - s.base_from_camera.translation()).norm(), 0.002);
  EXPECT_LT(testing::rotation_angle(x.linear(), s.base_from_camera.linear()), 0.2 * kDeg);

  const affctx::testing::Outcome bad =
      affctx::testing::run_affctx("calibrate --pairs " + write("two.json", R"({"pairs": [{"joints": [0]}]})").string());
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.output.find("two.json"), std::string::npos) << bad.output;
}

}  // namespace
}  // namespace affctx::arm
