// test_fuzz: every fuzz target (tests/fuzz/fuzz_*.cpp) without libFuzzer, replaying files through it.
// Usage: test_fuzz TARGET PATH...   (a PATH is a file or a folder of files, e.g. tests/fuzz/corpus/mat)
// Each file goes through the target as libFuzzer would give it; a broken contract aborts, failing the test.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "core/atomic_file.h"
#include "tests/fuzz/fuzz_input.h"

int main(int argc, char** argv) {
  const auto& targets = affctx::fuzz::replay_targets();
  const auto target = argc >= 2 ? targets.find(argv[1]) : targets.end();
  if (argc < 3 || target == targets.end()) {
    std::fprintf(stderr, "usage: test_fuzz TARGET PATH...\ntargets:");
    for (const auto& [name, run] : targets) std::fprintf(stderr, " %s", name.c_str());
    std::fprintf(stderr, "\n");
    return 2;
  }
  std::vector<std::filesystem::path> files;
  for (int i = 2; i < argc; ++i) {
    const std::filesystem::path path = argv[i];
    if (std::filesystem::is_directory(path)) {
      for (const auto& entry : std::filesystem::directory_iterator(path)) {
        if (entry.is_regular_file()) files.push_back(entry.path());
      }
    } else if (std::filesystem::is_regular_file(path)) {
      files.push_back(path);
    } else {
      std::fprintf(stderr, "test_fuzz: %s is neither a file nor a folder\n", path.c_str());
      return 2;
    }
  }
  std::sort(files.begin(), files.end());
  for (const auto& file : files) {
    std::string bytes;
    try {
      bytes = affctx::read_file_bytes(file, "the input");
    } catch (const std::exception& e) {
      std::fprintf(stderr, "test_fuzz: %s\n", e.what());
      return 2;
    }
    std::printf("%s: %s (%zu bytes)\n", target->first.c_str(), file.c_str(), bytes.size());
    std::fflush(stdout);
    target->second(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size());
  }
  std::printf("%s: %zu inputs, every one within the readers' contract\n", target->first.c_str(), files.size());
  return files.empty() ? 1 : 0;
}
