// The shared HDF5 sample cache: compressed samples read back exactly; a fill killed half-way is noticed and made
// again; two processes asking for the same samples at once share one fill; the cache file is never left half-made.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "datasets/cache.h"
#include "temp_dir.h"

namespace affctx::datasets {
namespace {

using testing::TempDir;
namespace fs = std::filesystem;

UmdSample sample_of(int k) {
  UmdSample s;
  s.id = "tool_01_" + std::to_string(k);
  s.category = "tool";
  s.category_index = k % 17;
  s.image = Tensor(Shape{3, 12, 16});
  for (int64_t i = 0; i < s.image.numel(); ++i) s.image.data()[i] = static_cast<float>((i * 7 + k) % 255) - 120.5f;
  s.label = cv::Mat(12, 16, CV_8U, cv::Scalar(k % 8));
  for (int a = 0; a < 7; ++a) s.ranks.push_back(cv::Mat(12, 16, CV_8U, cv::Scalar((a + k) % 3)));
  s.box = {1.f, 2.f, 10.f + k, 11.f};
  s.attributes[k % 7] = 1.f;
  s.scale = 0.5f;
  s.original_width = 32;
  s.original_height = 24;
  return s;
}

// n entries whose make() counts its calls (and optionally waits first, so that a fill lasts).
std::vector<CacheEntry> entries(int n, std::atomic<int>* made, int wait_ms = 0) {
  std::vector<CacheEntry> out;
  for (int k = 0; k < n; ++k)
    out.push_back({sample_of(k).id, "stamp" + std::to_string(k), [k, made, wait_ms]() -> std::optional<UmdSample> {
                     if (wait_ms > 0) std::this_thread::sleep_for(std::chrono::milliseconds(wait_ms));
                     ++*made;
                     return sample_of(k);
                   }});
  return out;
}

// Options whose messages go to `out`; fill_threads 0: one per core.
CacheOptions writing_to(std::ostream& out, int fill_threads = 0) {
  CacheOptions options;
  options.messages = &out;
  options.fill_threads = fill_threads;
  return options;
}

void expect_same(const UmdSample& a, const UmdSample& b) {
  ASSERT_EQ(a.image.numel(), b.image.numel());
  for (int64_t i = 0; i < a.image.numel(); ++i) ASSERT_EQ(a.image.data()[i], b.image.data()[i]);
  EXPECT_EQ(cv::countNonZero(a.label != b.label), 0);
  for (int r = 0; r < 7; ++r) EXPECT_EQ(cv::countNonZero(a.ranks[r] != b.ranks[r]), 0);
  EXPECT_EQ(a.box, b.box);
  EXPECT_EQ(a.attributes, b.attributes);
  EXPECT_EQ(a.category_index, b.category_index);
}

TEST(SampleCache, CompressedSamplesReadBackExactlyAndAFilledCacheIsNotFilledAgain) {
  TempDir dir;
  std::atomic<int> made{0};
  std::ostringstream messages;
  const CacheOptions options = writing_to(messages);
  {
    const SampleCache cache(dir.path(), "key", entries(5, &made), options);
    EXPECT_EQ(cache.filled(), 5u);
    for (int k = 0; k < 5; ++k) {
      const std::optional<UmdSample> back = cache.load(sample_of(k).id, "stamp" + std::to_string(k));
      ASSERT_TRUE(back.has_value());
      expect_same(*back, sample_of(k));
    }
    EXPECT_FALSE(cache.load(sample_of(0).id, "another stamp").has_value());
  }
  const SampleCache again(dir.path(), "key", entries(5, &made), options);
  EXPECT_EQ(again.filled(), 0u);
  EXPECT_EQ(made.load(), 5);
  // One more entry and one changed source: only those two are made; the rest are kept.
  std::vector<CacheEntry> more = entries(6, &made);
  more[2].stamp = "changed";
  const SampleCache grown(dir.path(), "key", more, options);
  EXPECT_EQ(grown.filled(), 2u);
  EXPECT_EQ(made.load(), 7);
  EXPECT_TRUE(grown.load(sample_of(2).id, "changed").has_value());
  EXPECT_TRUE(grown.load(sample_of(4).id, "stamp4").has_value());
}

TEST(SampleCache, AFillKilledHalfWayIsNoticedAndMadeAgain) {
  TempDir dir;
  std::atomic<int> made{0};
  std::string path;
  {
    std::ostringstream sink;
    const CacheOptions quiet = writing_to(sink);
    path = SampleCache(dir.path(), "key", entries(1, &made), quiet).path();  // the file name of this key
  }
  fs::remove(path);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {  // a fill of 400 samples, 20 ms each, one thread: killed long before it ends
    std::atomic<int> child_made{0};
    std::ostringstream sink;
    const CacheOptions slow = writing_to(sink, 1);
    SampleCache cache(dir.path(), "key", entries(400, &child_made, 20), slow);
    ::_exit(0);
  }
  // Kill it once its partial file exists (the fill writes <cache>.filling, never the cache file itself).
  const std::string filling = path + ".filling";
  for (int i = 0; i < 2000 && !fs::exists(filling); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  ::kill(child, SIGKILL);
  int status = 0;
  ::waitpid(child, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the fill ended before it was killed";
  EXPECT_TRUE(fs::exists(filling));
  EXPECT_FALSE(fs::exists(path)) << "a killed fill must not leave a half-made cache file";

  std::ostringstream messages;
  const CacheOptions options = writing_to(messages);
  const SampleCache cache(dir.path(), "key", entries(10, &made), options);
  EXPECT_NE(messages.str().find("was interrupted"), std::string::npos) << messages.str();
  EXPECT_EQ(cache.filled(), 10u);
  EXPECT_FALSE(fs::exists(filling));
  for (int k = 0; k < 10; ++k) EXPECT_TRUE(cache.load(sample_of(k).id, "stamp" + std::to_string(k)).has_value());
}

TEST(SampleCache, TwoProcessesAskingAtOnceShareOneFill) {
  TempDir dir;
  constexpr int kSamples = 30;
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    std::atomic<int> made{0};
    std::ostringstream sink;
    const CacheOptions options = writing_to(sink, 1);
    const SampleCache cache(dir.path(), "key", entries(kSamples, &made, 5), options);
    bool all = true;
    for (int k = 0; k < kSamples; ++k) all = all && cache.load(sample_of(k).id, "stamp" + std::to_string(k)).has_value();
    ::_exit(!all ? 3 : cache.filled() == 0 ? 0 : cache.filled() == kSamples ? 1 : 2);
  }
  std::atomic<int> made{0};
  std::ostringstream sink;
  const CacheOptions options = writing_to(sink, 1);
  const SampleCache cache(dir.path(), "key", entries(kSamples, &made, 5), options);
  int status = 0;
  ::waitpid(child, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  const int child_code = WEXITSTATUS(status);
  ASSERT_LE(child_code, 1) << "the other process saw a partial cache (3) or made only part of it (2)";
  // Whichever came first made every sample; the other made none and read them.
  EXPECT_EQ(cache.filled() + (child_code == 1 ? kSamples : 0), static_cast<size_t>(kSamples));
  for (int k = 0; k < kSamples; ++k) EXPECT_TRUE(cache.load(sample_of(k).id, "stamp" + std::to_string(k)).has_value());
}

TEST(SampleCache, AMakeThatThrowsFailsTheFillAndLeavesTheCacheAsItWas) {
  TempDir dir;
  std::atomic<int> made{0};
  std::ostringstream sink;
  const CacheOptions options = writing_to(sink);
  const std::string path = SampleCache(dir.path(), "key", entries(3, &made), options).path();
  std::vector<CacheEntry> failing = entries(5, &made);
  failing[4].make = []() -> std::optional<UmdSample> { throw std::runtime_error("disk on fire"); };
  EXPECT_THROW(SampleCache(dir.path(), "key", failing, options), std::runtime_error);
  EXPECT_FALSE(fs::exists(path + ".filling"));
  const SampleCache kept(dir.path(), "key", entries(3, &made), options);
  EXPECT_EQ(kept.filled(), 0u);  // the three made before are still there
  // A sample that cannot be made (a bad frame) is remembered as such, not tried at every open.
  std::vector<CacheEntry> bad = entries(4, &made);
  bad[3].make = []() -> std::optional<UmdSample> { return std::nullopt; };
  EXPECT_EQ(SampleCache(dir.path(), "key", bad, options).filled(), 1u);
  const SampleCache after(dir.path(), "key", bad, options);
  EXPECT_EQ(after.filled(), 0u);
  EXPECT_FALSE(after.load(sample_of(3).id, "stamp3").has_value());
}

}  // namespace
}  // namespace affctx::datasets
