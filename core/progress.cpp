#include "core/progress.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <numeric>
#include <sstream>

namespace affctx {
namespace {

bool is_terminal(const std::ostream& out) {
  if (&out == &std::cout) return ::isatty(STDOUT_FILENO) == 1;
  if (&out == &std::cerr || &out == &std::clog) return ::isatty(STDERR_FILENO) == 1;
  return false;
}

double mean(const std::deque<double>& values) {
  if (values.empty()) return std::nan("");
  return std::accumulate(values.begin(), values.end(), 0.0) / static_cast<double>(values.size());
}

std::string format_number(double value) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.4g", value);
  return text;
}

}  // namespace

std::string format_duration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "--:--";
  const int64_t total = static_cast<int64_t>(std::llround(seconds));
  char text[32];
  if (total >= 3600) {
    std::snprintf(text, sizeof(text), "%lld:%02lld:%02lld", static_cast<long long>(total / 3600),
                  static_cast<long long>(total / 60 % 60), static_cast<long long>(total % 60));
  } else {
    std::snprintf(text, sizeof(text), "%02lld:%02lld", static_cast<long long>(total / 60),
                  static_cast<long long>(total % 60));
  }
  return text;
}

Progress::Progress(std::ostream& out, ProgressOptions options)
    : out_(out),
      options_(options),
      bar_(options.style == ProgressStyle::Bar || (options.style == ProgressStyle::Auto && is_terminal(out))) {
  if (options_.window < 1) options_.window = 1;
  if (options_.log_every < 1) options_.log_every = 1;
}

double Progress::running_mean(const std::string& term) const {
  for (const auto& [name, values] : terms_)
    if (name == term) return mean(values);
  return std::nan("");
}

std::string Progress::status_line(int64_t iteration, double lr) const {
  std::ostringstream line;
  if (options_.iterations_per_epoch > 0) {
    const int64_t epochs = (options_.total_iterations + options_.iterations_per_epoch - 1) /
                           options_.iterations_per_epoch;
    const int64_t epoch = std::min(epochs, (iteration - 1) / options_.iterations_per_epoch + 1);
    line << "epoch " << epoch << "/" << epochs << " ";
  }
  line << "it " << iteration << "/" << options_.total_iterations;
  const double seconds_per_iteration = mean(seconds_);
  if (seconds_per_iteration > 0) {
    line << " " << format_number(static_cast<double>(options_.images_per_iteration) / seconds_per_iteration)
         << " img/s";
    line << " ETA " << format_duration(seconds_per_iteration *
                                       static_cast<double>(options_.total_iterations - iteration));
  }
  if (!std::isnan(lr)) line << " lr " << format_number(lr);
  for (const auto& [name, values] : terms_) line << " " << name << " " << format_number(mean(values));
  return line.str();
}

void Progress::update(int64_t iteration, const std::vector<std::pair<std::string, double>>& losses, double lr,
                      double seconds) {
  last_iteration_ = iteration;
  auto push = [this](std::deque<double>& window, double value) {
    window.push_back(value);
    while (window.size() > static_cast<size_t>(options_.window)) window.pop_front();
  };
  push(seconds_, seconds);
  for (const auto& loss : losses) {
    auto it = std::find_if(terms_.begin(), terms_.end(), [&](const auto& term) { return term.first == loss.first; });
    if (it == terms_.end()) {
      terms_.emplace_back(loss.first, std::deque<double>());
      it = terms_.end() - 1;
    }
    push(it->second, loss.second);
  }
  if (bar_) {
    const int width = 20;
    const double fraction = options_.total_iterations > 0
                                ? std::min(1.0, double(iteration) / double(options_.total_iterations))
                                : 0.0;
    const int filled = static_cast<int>(fraction * width);
    // "\x1b[K" clears what a longer previous line left to the right.
    out_ << "\r[" << std::string(filled, '#') << std::string(width - filled, '.') << "] "
         << status_line(iteration, lr) << "\x1b[K" << std::flush;
    bar_drawn_ = true;
  } else if (iteration % options_.log_every == 0 || iteration == options_.total_iterations) {
    out_ << status_line(iteration, lr) << "\n" << std::flush;
  }
}

void Progress::message(const std::string& text) {
  if (bar_ && bar_drawn_) out_ << "\r\x1b[K";
  out_ << text << "\n";
  bar_drawn_ = false;
  out_ << std::flush;
}

void Progress::finish() {
  if (bar_ && bar_drawn_) out_ << "\n" << std::flush;
  bar_drawn_ = false;
}

}  // namespace affctx
