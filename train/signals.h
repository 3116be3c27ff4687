// Stop requests for long runs: while a StopSignalScope lives, SIGINT and SIGTERM set a flag that the training loop
// polls between iterations (stop_requested()), so it can write a checkpoint and exit cleanly. A second signal
// while a stop is pending gets the default action (a user pressing Ctrl-C twice really wants out). The previous
// handlers come back when the scope ends. One scope at a time.
#pragma once

namespace affctx {
namespace train {

class StopSignalScope {
 public:
  StopSignalScope();  // throws std::logic_error if another scope is active
  ~StopSignalScope();
  StopSignalScope(const StopSignalScope&) = delete;
  StopSignalScope& operator=(const StopSignalScope&) = delete;
};

// Whether SIGINT or SIGTERM arrived since the scope was installed (or since clear_stop_request()).
bool stop_requested();
// The signal that asked to stop (SIGINT or SIGTERM), 0 if none.
int stop_signal();
void clear_stop_request();

}  // namespace train
}  // namespace affctx
