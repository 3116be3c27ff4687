// CPU seconds used by the whole process so far (all threads), for the benchmark commands: on a shared machine,
// where wall time depends on the other tenants, this shows how much work a case took.
#pragma once

#include <ctime>

namespace affctx::apps {

inline double process_cpu_seconds() {
  timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

}  // namespace affctx::apps
