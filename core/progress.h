// Progress of a long run. On a terminal: one line redrawn with '\r' (epoch, iteration/total, images/s, ETA and the
// running mean of each loss term); elsewhere (a log file, CI): one plain line every `log_every` iterations and at
// the end. Timings come from the caller (seconds per iteration, which the loss log records too), so the output is
// deterministic under test.
#pragma once

#include <cstdint>
#include <deque>
#include <iosfwd>
#include <string>
#include <utility>
#include <vector>

namespace affctx {

enum class ProgressStyle { Auto, Bar, Plain };

struct ProgressOptions {
  int64_t total_iterations = 0;
  int64_t iterations_per_epoch = 0;  // 0: no epoch shown
  int64_t images_per_iteration = 1;
  int log_every = 20;                // plain style
  int window = 20;                   // iterations in the running means and speed
  ProgressStyle style = ProgressStyle::Auto;  // Auto: a bar when the stream is std::cout/std::cerr on a terminal
};

class Progress {
 public:
  Progress(std::ostream& out, ProgressOptions options);

  // Reports that `iteration` (1-based count of finished iterations) took `seconds` and gave these loss terms;
  // a NaN `lr` (work that is not training, such as evaluation) leaves the learning rate out of the line.
  void update(int64_t iteration, const std::vector<std::pair<std::string, double>>& losses, double lr,
              double seconds);
  // Prints a line of its own (a checkpoint saved, a warning) without leaving a half-drawn bar behind it.
  void message(const std::string& text);
  // Ends the bar's line.
  void finish();

  bool uses_bar() const { return bar_; }
  // Running mean of a loss term over the window (NaN if never reported).
  double running_mean(const std::string& term) const;

 private:
  std::string status_line(int64_t iteration, double lr) const;

  std::ostream& out_;
  ProgressOptions options_;
  bool bar_;
  bool bar_drawn_ = false;
  int64_t last_iteration_ = 0;
  std::vector<std::pair<std::string, std::deque<double>>> terms_;
  std::deque<double> seconds_;
};

// "1:02:03" / "02:03"
std::string format_duration(double seconds);

}  // namespace affctx
