// The checks of what files declare (core/input_limits.h) and of JSON values (core/json_file.h) that the readers of
// outside files share.
#include <gtest/gtest.h>

#include <fstream>
#include <limits>

#include "core/input_limits.h"
#include "core/json_file.h"
#include "tests/train/temp_dir.h"

namespace affctx {
namespace {

using train::error_of;

TEST(InputLimits, WhatAFileDeclaresMustFitInWhatItCanHold) {
  train::TempDir dir;
  const std::filesystem::path file = dir / "small.bin";
  std::ofstream(file) << std::string(1000, 'a');
  EXPECT_EQ(max_decodable_bytes(1000), 1000u * 1032u + (1u << 20));
  EXPECT_EQ(max_decodable_bytes(std::numeric_limits<uint64_t>::max()), std::numeric_limits<uint64_t>::max());
  // Compressed data may expand up to deflate's ratio; data stored as it is must be in the file.
  EXPECT_EQ(check_declared_size(file, "x", {480, 640}, 1), 480u * 640u);
  EXPECT_EQ(check_declared_size(file, "x", {10, 0, 100}, 8), 0u);  // empty
  // Empty too, but loops over the other dimensions would run 10 x 2^30 times: refused as if the 0 were a 1.
  EXPECT_NE(error_of<std::runtime_error>([&] { check_declared_size(file, "x", {10, 0, 1u << 30}, 8); }).find("10x0x1073741824"),
            std::string::npos);
  EXPECT_EQ(check_declared_size(file, "x", {250}, 4, false), 1000u);
  const std::string too_big =
      error_of<std::runtime_error>([&] { check_declared_size(file, "dataset 'w'", {100000, 100000}, 4); });
  EXPECT_NE(too_big.find(file.string()), std::string::npos) << too_big;
  EXPECT_NE(too_big.find("dataset 'w' declares 100000x100000 values of 4 bytes"), std::string::npos) << too_big;
  EXPECT_NE(too_big.find("a file of 1000 bytes"), std::string::npos) << too_big;
  EXPECT_NE(error_of<std::runtime_error>([&] { check_declared_size(file, "x", {251}, 4, false); }), "");
  // A product that overflows 64 bits is refused, not wrapped around.
  EXPECT_NE(error_of<std::runtime_error>([&] { check_declared_size(file, "x", {1ull << 40, 1ull << 40, 1ull << 40}, 1); }), "");
  EXPECT_NE(error_of<std::runtime_error>([&] { check_declared_size(dir / "absent.bin", "x", {1}, 1); }).find("absent.bin"),
            std::string::npos);
}

TEST(JsonValues, NumbersInARangeAndFormatsOfAnyType) {
  const nlohmann::json j = nlohmann::json::parse(R"({"a": 0.5, "big": 1e300, "s": "x", "list": [1, [2, 3]]})");
  EXPECT_EQ(json_number_in(j["a"], "a", 0, 1), 0.5);
  EXPECT_NE(error_of<std::invalid_argument>([&] { json_number_in(j["big"], "big", -3.4e38, 3.4e38); }).find("big: 1e+300 is outside"),
            std::string::npos);
  EXPECT_NE(error_of<std::invalid_argument>([&] { json_number_in(j["s"], "s", 0, 1); }).find("s: expected a number, got \"x\""),
            std::string::npos);
  // A list is named by its type, not printed (it could be the whole file).
  EXPECT_NE(error_of<std::invalid_argument>([&] { finite_json_number(j["list"], "list"); }).find("got array"), std::string::npos);
  EXPECT_TRUE(json_format_is(nlohmann::json{{"format", "f-1"}}, "f-1"));
  EXPECT_FALSE(json_format_is(nlohmann::json{{"format", 3}}, "f-1"));
  EXPECT_FALSE(json_format_is(nlohmann::json::array({"format"}), "f-1"));
  EXPECT_FALSE(json_format_is(nlohmann::json{{"other", "f-1"}}, "f-1"));
}

}  // namespace
}  // namespace affctx
