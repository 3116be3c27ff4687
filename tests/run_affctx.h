// Runs the built `affctx` (serial OpenMP: small networks run faster on one thread here) with its arguments and
// captures stdout and stderr together, for the tests of the commands. Needs AFFCTX_BINARY_DIR (tests/CMakeLists).
#pragma once

#include <sys/wait.h>

#include <cstdio>
#include <string>

namespace affctx::testing {

struct Outcome {
  int exit_code = -1;  // -1: the binary did not start or did not exit normally
  std::string output;
};

inline std::string quoted(const std::string& s) { return "'" + s + "'"; }

inline Outcome run_affctx(const std::string& arguments) {
  const std::string command =
      "OMP_NUM_THREADS=1 " + quoted(AFFCTX_BINARY_DIR "/affctx") + " " + arguments + " 2>&1";
  Outcome outcome;
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return outcome;
  char buffer[4096];
  while (size_t n = fread(buffer, 1, sizeof(buffer), pipe)) outcome.output.append(buffer, n);
  const int status = pclose(pipe);
  outcome.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return outcome;
}

}  // namespace affctx::testing
