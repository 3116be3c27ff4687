#include "train/lr_schedule.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace affctx {
namespace train {

StepSchedule::StepSchedule(StepScheduleOptions options) : options_(options) {
  if (!(options_.base_lr > 0.0)) throw std::invalid_argument("lr schedule: base_lr must be > 0");
  if (!(options_.gamma > 0.0)) throw std::invalid_argument("lr schedule: gamma must be > 0");
  if (options_.step_iters < 0) throw std::invalid_argument("lr schedule: step_iters must be >= 0 (0 = no decay)");
  if (options_.warmup_iters < 0) throw std::invalid_argument("lr schedule: warmup_iters must be >= 0");
  if (!(options_.warmup_start_factor > 0.0 && options_.warmup_start_factor <= 1.0))
    throw std::invalid_argument("lr schedule: warmup_start_factor must be in (0, 1]");
}

double StepSchedule::lr_at(int64_t iter) const {
  if (iter < 0) throw std::invalid_argument("lr schedule: negative iteration " + std::to_string(iter));
  double lr = options_.base_lr;
  if (options_.step_iters > 0) lr *= std::pow(options_.gamma, static_cast<double>(iter / options_.step_iters));
  if (iter < options_.warmup_iters) {
    const double progress = static_cast<double>(iter) / static_cast<double>(options_.warmup_iters);
    lr *= options_.warmup_start_factor + (1.0 - options_.warmup_start_factor) * progress;
  }
  return lr;
}

}  // namespace train
}  // namespace affctx
