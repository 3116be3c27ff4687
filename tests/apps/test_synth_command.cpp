// `affctx synth` end to end: progress over the frames (plain lines when not on a terminal) and where the dataset
// went, and the same bytes as the library writes without progress.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <regex>
#include <string>

#include "synth/synth.h"
#include "tests/run_affctx.h"
#include "tests/train/temp_dir.h"

namespace affctx::apps {
namespace {

namespace fs = std::filesystem;

std::string bytes_of(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(SynthCommand, ShowsProgressOverTheFramesAndWhereTheDatasetIs) {
  train::TempDir dir;
  const fs::path out = dir / "synth";
  const auto r = testing::run_affctx("synth --out " + testing::quoted(out.string()) +
                                     " --tools-per-category 1 --frames-per-tool 3 --size 64x48 --seed 5");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // 17 tools x 3 frames: a line at frame 50 and at the last one, with the rate and the time left.
  EXPECT_TRUE(std::regex_search(r.output, std::regex("(^|\n)it 50/51 [0-9.e+]+ img/s ETA [0-9:]+\n"))) << r.output;
  EXPECT_TRUE(std::regex_search(r.output, std::regex("(^|\n)it 51/51 [0-9.e+]+ img/s ETA 00:00\n"))) << r.output;
  EXPECT_NE(r.output.find("wrote 51 frames of 17 tools (64x48, 3d) to " + out.string()), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("contact sheet: " + (out / "contact_sheet.png").string()), std::string::npos) << r.output;

  // The progress is the terminal's only: the files are those of the library's quiet run.
  datasets::SynthOptions quiet;
  quiet.out = (dir / "quiet").string();
  quiet.tools_per_category = 1;
  quiet.frames_per_tool = 3;
  quiet.width = 64;
  quiet.height = 48;
  quiet.seed = 5;
  datasets::synthesize_dataset(quiet);
  size_t files = 0;
  for (const auto& entry : fs::recursive_directory_iterator(out)) {
    if (!entry.is_regular_file()) continue;
    const fs::path twin = dir / "quiet" / fs::relative(entry.path(), out);
    ASSERT_TRUE(fs::exists(twin)) << twin;
    EXPECT_EQ(bytes_of(entry.path()), bytes_of(twin)) << entry.path();
    ++files;
  }
  EXPECT_GT(files, 51u * 4);  // every frame's files, the split files and the contact sheet
}

}  // namespace
}  // namespace affctx::apps
