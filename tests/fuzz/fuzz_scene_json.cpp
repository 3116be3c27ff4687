// A rendered frame's scene JSON (<stem>_scene.json of the 3D world and of the table-top scenes): the camera the arm
// takes from it (robot/camera.h), the tool's true parts the trials check against (trials/scene_truth.h) and the
// table-top scene (sim/tabletop_json.h). The file's reader names the file; the JSON readers name the key.
#include "core/json_file.h"
#include "robot/camera.h"
#include "sim/tabletop_json.h"
#include "tests/fuzz/fuzz_input.h"
#include "trials/scene_truth.h"

AFFCTX_FUZZ_TARGET(scene_json) {
  using namespace affctx;
  const std::filesystem::path file = fuzz::write_input(data, size, "fuzz_scene.json");
  nlohmann::json scene;
  bool parsed = false;
  fuzz::expect_contract_on_file("read_json_file", file, [&] {
    scene = read_json_file(file, "the scene");
    parsed = true;
  });
  if (!parsed) return;
  const Eigen::Isometry3d world_from_base = Eigen::Isometry3d::Identity();
  fuzz::expect_contract("camera_from_scene", "", [&] { arm::camera_from_scene(scene, world_from_base); });
  fuzz::expect_contract("true_parts", "", [&] { arm::true_parts(scene, world_from_base); });
  fuzz::expect_contract("tabletop_from_json", "", [&] { sim::tabletop_from_json(scene); });
}
