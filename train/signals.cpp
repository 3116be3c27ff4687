#include "train/signals.h"

#include <atomic>
#include <csignal>
#include <stdexcept>

namespace affctx {
namespace train {
namespace {

// Lock-free atomics are async-signal-safe; static_asserted below.
std::atomic<int> g_signal{0};
std::atomic<bool> g_active{false};
struct sigaction g_previous_int;
struct sigaction g_previous_term;
static_assert(std::atomic<int>::is_always_lock_free, "the stop flag must be lock-free to be set from a handler");

extern "C" void on_stop_signal(int signal_number) {
  int expected = 0;
  if (!g_signal.compare_exchange_strong(expected, signal_number)) {
    // Already stopping: fall back to the default action for this signal.
    std::signal(signal_number, SIG_DFL);
    std::raise(signal_number);
  }
}

}  // namespace

StopSignalScope::StopSignalScope() {
  if (g_active.exchange(true)) throw std::logic_error("StopSignalScope: a scope is already installed");
  g_signal.store(0);
  struct sigaction action {};
  action.sa_handler = on_stop_signal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESTART;  // blocking reads (data loading) continue rather than fail with EINTR
  sigaction(SIGINT, &action, &g_previous_int);
  sigaction(SIGTERM, &action, &g_previous_term);
}

StopSignalScope::~StopSignalScope() {
  sigaction(SIGINT, &g_previous_int, nullptr);
  sigaction(SIGTERM, &g_previous_term, nullptr);
  g_active.store(false);
}

bool stop_requested() { return g_signal.load() != 0; }
int stop_signal() { return g_signal.load(); }
void clear_stop_request() { g_signal.store(0); }

}  // namespace train
}  // namespace affctx
