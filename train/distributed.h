// The ranks of a data-parallel training (train/trainer.h) and what they exchange, over MPI.
//
// A process started by mpirun (Open MPI sets OMPI_COMM_WORLD_SIZE; PMI and PMIx launchers set theirs) joins the
// MPI world once a DistributedSession exists; any other process is a world of one in which every collective is
// a no-op and MPI is never initialised, so one-process runs behave (and cost) exactly as before MPI.
//
// Everything here is collective: every rank of the communicator calls it, in the same order, with the same sizes.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "layers/module.h"

namespace affctx::train {

// An error that every rank of the job raised together (the ranks agreed on it): each may end normally, and it is
// printed once: by rank 0 when every rank saw it, else by the rank that saw it (reported_here()). what() is
// "error on rank 1 of 2: <message>" or "error on every rank (2 ranks): <message>"; on one process, the message.
// Any other exception on one rank of several leaves the others waiting in a collective: that rank must abort the
// job (Communicator::abort).
class RanksAgreedError : public std::runtime_error {
 public:
  static constexpr int kEveryRank = -1;
  // `rank`: the rank whose error it is, or kEveryRank; `ranks`: the job's size.
  RanksAgreedError(const std::string& message, int rank, int ranks, bool reported_here);
  bool reported_here() const { return reported_here_; }

 private:
  bool reported_here_;
};

// True when this process was started by mpirun (or another MPI launcher) as one of several ranks.
bool launched_by_mpi();

// MPI for the lifetime of the object: MPI_Init_thread (funneled: only the thread that made the session calls MPI)
// when launched_by_mpi(), MPI_Finalize at the end. Make one in main (or a command), before Communicator::world().
class DistributedSession {
 public:
  DistributedSession();
  ~DistributedSession();
  DistributedSession(const DistributedSession&) = delete;
  DistributedSession& operator=(const DistributedSession&) = delete;
  bool active() const { return initialised_; }

 private:
  bool initialised_ = false;
};

class Communicator {
 public:
  // MPI_COMM_WORLD inside a DistributedSession of an MPI-launched process; otherwise the world of one. Throws
  // std::logic_error when launched by MPI but no DistributedSession was made.
  static const Communicator& world();
  // This process alone (MPI_COMM_SELF, or the world of one): a reference run inside an MPI job.
  static const Communicator& self();

  int rank() const { return rank_; }
  int size() const { return size_; }
  bool is_root() const { return rank_ == 0; }

  // In place, over all ranks: the element-wise sum (floats and doubles) or maximum (int64).
  void allreduce_sum(float* data, size_t count) const;
  void allreduce_sum(double* data, size_t count) const;
  void allreduce_max(int64_t* data, size_t count) const;
  // The smallest and the largest of `value` over the ranks (one allreduce): equal when every rank holds the same.
  std::pair<int64_t, int64_t> min_max(int64_t value) const;
  // Root's bytes to every rank.
  void broadcast(void* data, size_t bytes, int root) const;
  std::string broadcast(const std::string& text, int root) const;
  void barrier() const;
  // Ends every rank of the job at once (after an error that only some ranks saw, where waiting would hang).
  [[noreturn]] void abort(int exit_code) const;

  struct Handle;  // the MPI communicator, hidden so that users of this header need no MPI headers

 private:
  Communicator() = default;
  std::shared_ptr<const Handle> handle_;  // null: the world of one
  int rank_ = 0, size_ = 1;
};

// The ranks' agreement on a phase that each does on its own (the setup before the first iteration: the config, the
// dataset, the model, the checkpoint): every rank calls it with its error (empty: none). It returns when no rank
// failed; otherwise every rank throws RanksAgreedError, of every rank when each failed with the same message (one
// allreduce of the failed flags and of a digest of the messages), else of each failing rank with its own.
void agree_on_error(const Communicator& comm, const std::string& error);

// Runs `work`, this rank's own part of a phase (no collective inside it: a rank that throws skips the rest), and
// agrees on how it went on every rank (agree_on_error). On one process an exception propagates as it was thrown.
template <typename Work>
void run_agreed(const Communicator& comm, Work&& work) {
  if (comm.size() == 1) {
    work();
    return;
  }
  std::string error;
  try {
    work();
  } catch (const std::exception& e) {
    error = e.what();
    if (error.empty()) error = "an error without a message";
  }
  agree_on_error(comm, error);
}

// Gradient averaging over ranks, PyTorch DDP's way: the gradients of the trainable parameters packed into buckets
// of at most `bucket_bytes` in reverse parameter order (the order backward finishes them), each bucket one
// MPI_Allreduce, the sums written back. The callers scale each rank's loss by 1 / (images over all ranks), so the
// sum is the mean. A parameter whose gradient is undefined on every rank stays undefined (the optimiser skips it
// as on one process); one defined on some ranks only gets zeros where it is missing.
class GradientAverager {
 public:
  GradientAverager(std::vector<NamedParameter> trainable, size_t bucket_bytes = 25u << 20);
  // Which parameters have a gradient here (1) or not (0), in parameter order: to be max-reduced with the step's
  // other agreement before average().
  std::vector<int64_t> defined_flags() const;
  // The first parameter whose local gradient holds a NaN or infinity (empty when none): checked before the sum,
  // so that the rank it came from can be named.
  std::string first_non_finite() const;
  // Sums the gradients over `comm`; `defined_anywhere` is defined_flags() max-reduced over the ranks.
  void sum(const Communicator& comm, const std::vector<int64_t>& defined_anywhere);
  size_t buckets() const { return buckets_.size(); }
  double seconds_last() const { return seconds_last_; }  // wall time of the last sum (packing included)

 private:
  std::vector<NamedParameter> params_;
  std::vector<std::vector<size_t>> buckets_;  // parameter indices, reverse order
  std::vector<float> buffer_;
  double seconds_last_ = 0;
};

// Broadcasts every tensor's values from `root` (rank 0's initial parameters, so that all replicas start equal).
void broadcast_parameters(const Communicator& comm, const std::vector<NamedParameter>& params, int root = 0);

// A 64-bit digest of the parameters' bytes: equal on all ranks while the replicas are bit-identical.
uint64_t parameter_digest(const std::vector<NamedParameter>& params);

}  // namespace affctx::train
