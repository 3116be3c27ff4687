// Shared by the sim tests: whether a tool model rests stably on a flat support.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "sim/tool_model.h"

namespace affctx::sim::testing {

// Resting: the model touches its support (within 1 mm), is not sunk into it (by more than 1 mm), its centre of mass
// lies over its contact polygon, and tipping it by 1.7 degrees any way does not lower it (by more than 0.01 mm).
inline void expect_rests_stably(const ToolModel& tool, const std::string& what) {
  const double step = 0.001;
  std::vector<cv::Point2f> contacts;
  bool sunk = false;
  for (double x = tool.aabb_min.x(); x <= tool.aabb_max.x(); x += step) {
    for (double y = tool.aabb_min.y(); y <= tool.aabb_max.y(); y += step) {
      if (tool_sdf(tool, Vec3(x, y, -0.001)) < 0) sunk = true;
      if (tool_sdf(tool, Vec3(x, y, 0.001)) < 0) contacts.emplace_back(static_cast<float>(x), static_cast<float>(y));
    }
  }
  EXPECT_FALSE(sunk) << what << " is sunk below its support by more than 1 mm";
  ASSERT_FALSE(contacts.empty()) << what << " floats more than 1 mm above its support";
  std::vector<cv::Point2f> hull;
  cv::convexHull(contacts, hull);
  const cv::Point2f com(static_cast<float>(tool.center_of_mass.x()), static_cast<float>(tool.center_of_mass.y()));
  EXPECT_GE(cv::pointPolygonTest(hull, com, true), -0.0015) << what << ": the centre of mass is off its contacts";
  const auto height = [&](const Vec3& up) { return tool.center_of_mass.dot(up) + tool_support(tool, -up); };
  const double rest = height(Vec3::UnitZ());
  for (int k = 0; k < 8; ++k) {
    const double a = 3.14159265358979323846 / 4 * k;
    const Vec3 tipped = (Vec3::UnitZ() + 0.03 * Vec3(std::cos(a), std::sin(a), 0)).normalized();
    EXPECT_GE(height(tipped), rest - 1e-5) << what << " tips over towards " << a;
  }
}

}  // namespace affctx::sim::testing
