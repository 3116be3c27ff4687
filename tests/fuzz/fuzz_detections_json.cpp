// The JSON files the arm and the evaluator read besides scenes: a prediction (DIR/detections.json with its
// label.png; eval/prediction_io.h), a class detector's boxes (planning/association.h), a kept state
// (planning/state_keeper.h) and hand-eye calibration pairs (robot/calibration_io.h).
#include <opencv2/imgcodecs.hpp>

#include "eval/prediction_io.h"
#include "planning/association.h"
#include "planning/state_keeper.h"
#include "robot/calibration_io.h"
#include "tests/fuzz/fuzz_input.h"

AFFCTX_FUZZ_TARGET(detections_json) {
  using namespace affctx;
  static const cv::Size frame_size(8, 6);
  static const std::filesystem::path prediction_dir = [] {
    const std::filesystem::path dir = fuzz::scratch_dir() / "prediction";
    std::filesystem::create_directories(dir);
    cv::Mat label(frame_size, CV_8U, cv::Scalar(0));
    label(cv::Rect(2, 1, 4, 3)).setTo(1);
    cv::imwrite((dir / "label.png").string(), label);
    return dir;
  }();
  const std::filesystem::path file = fuzz::write_input(data, size, "prediction/detections.json");
  fuzz::expect_contract_on_file("read_prediction", file, [&] { eval::read_prediction(prediction_dir, frame_size); });
  fuzz::expect_contract_on_file("read_class_detections", file, [&] { arm::read_class_detections(file); });
  fuzz::expect_contract_on_file("load_kept_state", file, [&] { arm::load_kept_state(file); });
  fuzz::expect_contract_on_file("read_calibration_pairs", file, [&] { arm::read_calibration_pairs(file); });
}
