// The per-iteration CSV of a run: "iteration,<term...>,lr,seconds", one row per iteration, flushed as written so a
// killed run loses at most the row in flight. Resuming from iteration R keeps the rows with iteration <= R and drops
// the ones a crashed run wrote beyond its last checkpoint, so the resumed log has each iteration once.
#pragma once

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

namespace affctx {
namespace train {

// A loss log read back: values[t][i] is term t at row i.
struct LossTable {
  std::vector<std::string> terms;
  std::vector<int64_t> iterations;
  std::vector<std::vector<double>> values;
  std::vector<double> lr;
  std::vector<double> seconds;
};

// Reads a loss log; throws std::runtime_error naming the file and line for a malformed one.
LossTable read_loss_log(const std::filesystem::path& path);

class LossLog {
 public:
  // Starts a fresh log (any old file is replaced) or, with `resume_after`, keeps the existing file's rows up to
  // that iteration (its header must list the same terms; a missing file starts fresh).
  LossLog(std::filesystem::path path, std::vector<std::string> terms, std::optional<int64_t> resume_after = {});

  // Appends one row; `values` follow the order of the terms given to the constructor.
  void append(int64_t iteration, const std::vector<double>& values, double lr, double seconds);

  const std::filesystem::path& path() const { return path_; }
  const std::vector<std::string>& terms() const { return terms_; }

 private:
  std::filesystem::path path_;
  std::vector<std::string> terms_;
  std::ofstream out_;
};

}  // namespace train
}  // namespace affctx
