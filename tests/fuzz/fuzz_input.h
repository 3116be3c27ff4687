// What every fuzz target shares (docs/design/hardening.md): the input as a file, for the readers that take a path,
// and the readers' contract, checked on every input. A reader given any bytes may return or throw a
// std::exception whose message names the file it read (and the key or line where there is one); anything else --
// a crash, another kind of exception, a message that does not say which file, a hang or a huge allocation (the
// last two caught by libFuzzer's -timeout and -malloc_limit_mb) -- is a finding, saved by libFuzzer with its input.
//
// A target is written once, as AFFCTX_FUZZ_TARGET(name) { ... }, and built two ways: with clang's libFuzzer
// (AFFCTX_FUZZ, scripts/fuzz.sh), one program per target; and in every other build as part of test_fuzz, which
// replays the committed corpus and the crashes found before (tests/fuzz/corpus/<name>, regressions/<name>) as
// ordinary tests, so a fixed finding stays fixed under GCC, the sanitizers and CI alike.
#pragma once

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <utility>

namespace affctx::fuzz {

// This process's folder for input files, under the system's temporary folder; removed at exit.
inline const std::filesystem::path& scratch_dir() {
  static const std::filesystem::path dir = [] {
    const std::filesystem::path d =
        std::filesystem::temp_directory_path() / ("affctx_fuzz_" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    std::atexit([] {
      std::error_code ignored;
      std::filesystem::remove_all(scratch_dir(), ignored);
    });
    return d;
  }();
  return dir;
}

// `data` as the file `name` in the scratch folder (written anew for each input).
inline std::filesystem::path write_input(const uint8_t* data, size_t size, const std::string& name) {
  const std::filesystem::path path = scratch_dir() / name;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  out.close();
  if (!out) {
    std::fprintf(stderr, "fuzz: cannot write %s\n", path.c_str());
    std::abort();
  }
  return path;
}

[[noreturn]] inline void broken_contract(const char* reader, const std::string& what) {
  std::fprintf(stderr, "fuzz: %s broke the readers' contract: %s\n", reader, what.c_str());
  std::abort();
}

// Calls read(). It may return, or throw a std::exception whose message is not empty and contains `named` (a file's
// name; empty: any message). Anything else aborts, so that libFuzzer keeps the input as a crash. With
// AFFCTX_FUZZ_VERBOSE set, says what each reader did (to see how far a seed gets).
template <class Read>
void expect_contract(const char* reader, const std::string& named, Read&& read) {
  static const bool verbose = std::getenv("AFFCTX_FUZZ_VERBOSE") != nullptr;
  try {
    read();
    if (verbose) std::fprintf(stderr, "  %s: read\n", reader);
  } catch (const std::exception& e) {
    const std::string message = e.what();
    if (verbose) std::fprintf(stderr, "  %s: %s\n", reader, message.c_str());
    if (message.empty()) broken_contract(reader, "an exception with an empty message");
    if (!named.empty() && message.find(named) == std::string::npos) {
      broken_contract(reader, "the message does not name " + named + ": " + message);
    }
  } catch (...) {
    broken_contract(reader, "threw something that is not a std::exception");
  }
}

// expect_contract for a reader of `file`: its message must name the file (by its name; a reader may print the path
// as it was given).
template <class Read>
void expect_contract_on_file(const char* reader, const std::filesystem::path& file, Read&& read) {
  expect_contract(reader, file.filename().string(), std::forward<Read>(read));
}

using FuzzTarget = void (*)(const uint8_t* data, size_t size);

// The targets of the replay program, by name.
inline std::map<std::string, FuzzTarget>& replay_targets() {
  static std::map<std::string, FuzzTarget> targets;
  return targets;
}

struct ReplayRegistration {
  ReplayRegistration(const char* name, FuzzTarget target) { replay_targets()[name] = target; }
};

}  // namespace affctx::fuzz

#ifdef AFFCTX_FUZZ_REPLAY
#define AFFCTX_FUZZ_TARGET(name)                                                              \
  static void affctx_fuzz_##name(const uint8_t* data, size_t size);                          \
  static const ::affctx::fuzz::ReplayRegistration affctx_fuzz_registration_##name(#name,     \
                                                                                 affctx_fuzz_##name); \
  static void affctx_fuzz_##name(const uint8_t* data, size_t size)
#else
#define AFFCTX_FUZZ_TARGET(name)                                                     \
  static void affctx_fuzz_##name(const uint8_t* data, size_t size);                 \
  extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {         \
    affctx_fuzz_##name(data, size);                                                  \
    return 0;                                                                        \
  }                                                                                  \
  static void affctx_fuzz_##name(const uint8_t* data, size_t size)
#endif
