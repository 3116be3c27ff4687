#include "train/distributed.h"

// The C API only (Open MPI's deprecated C++ bindings would need libmpi_cxx).
#define OMPI_SKIP_MPICXX 1
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <stdexcept>

namespace affctx::train {

struct Communicator::Handle {
  MPI_Comm comm;
};

namespace {

void check(int code, const char* what) {
  if (code == MPI_SUCCESS) return;
  char text[MPI_MAX_ERROR_STRING];
  int length = 0;
  MPI_Error_string(code, text, &length);
  throw std::runtime_error(std::string("MPI: ") + what + ": " + std::string(text, length));
}

// MPI counts are ints: long buffers go in pieces of at most this many elements.
constexpr size_t kMaxCount = static_cast<size_t>(std::numeric_limits<int>::max()) / 2;

template <typename T>
void allreduce(const std::shared_ptr<const Communicator::Handle>& handle, T* data, size_t count, MPI_Datatype type,
               MPI_Op op) {
  if (!handle) return;
  for (size_t done = 0; done < count; done += kMaxCount) {
    const int n = static_cast<int>(std::min(kMaxCount, count - done));
    check(MPI_Allreduce(MPI_IN_PLACE, data + done, n, type, op, handle->comm), "MPI_Allreduce");
  }
}

}  // namespace

RanksAgreedError::RanksAgreedError(const std::string& message, int rank, int ranks, bool reported_here)
    : std::runtime_error(ranks <= 1          ? message
                         : rank == kEveryRank ? "error on every rank (" + std::to_string(ranks) + " ranks): " + message
                                              : "error on rank " + std::to_string(rank) + " of " +
                                                    std::to_string(ranks) + ": " + message),
      reported_here_(reported_here) {}

bool launched_by_mpi() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK"}) {
    const char* value = std::getenv(name);
    if (value && *value) return true;
  }
  return false;
}

DistributedSession::DistributedSession() {
  if (!launched_by_mpi()) return;
  int already = 0;
  MPI_Initialized(&already);
  if (already) return;  // an outer session owns it
  // A rank waiting in a collective for a slower rank gives up its core (sched_yield) instead of spinning on it, so
  // that the rank's own decoding thread (niced by the training loop) runs in that wait. mpirun's or the user's
  // setting, when there is one, wins. Measured in docs/benchmarks/training_ranks.md.
  ::setenv("OMPI_MCA_mpi_yield_when_idle", "1", /*overwrite=*/0);
  int provided = 0;
  check(MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided), "MPI_Init_thread");
  // Errors come back as codes (turned into exceptions by check()) instead of aborting inside MPI.
  MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_RETURN);
  initialised_ = true;
}

DistributedSession::~DistributedSession() {
  if (!initialised_) return;
  int finalized = 0;
  MPI_Finalized(&finalized);
  if (!finalized) MPI_Finalize();
}

const Communicator& Communicator::world() {
  if (!launched_by_mpi()) return self();
  int initialised = 0;
  MPI_Initialized(&initialised);
  if (!initialised)
    throw std::logic_error("Communicator::world(): started by mpirun but MPI is not initialised (make a "
                           "DistributedSession first)");
  static const Communicator world = [] {
    Communicator c;
    c.handle_ = std::make_shared<Handle>(Handle{MPI_COMM_WORLD});
    MPI_Comm_rank(MPI_COMM_WORLD, &c.rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &c.size_);
    return c;
  }();
  return world;
}

const Communicator& Communicator::self() {
  static const Communicator local;
  return local;  // one rank: every collective is the identity, with or without MPI
}

void Communicator::allreduce_sum(float* data, size_t count) const {
  allreduce(handle_, data, count, MPI_FLOAT, MPI_SUM);
}
void Communicator::allreduce_sum(double* data, size_t count) const {
  allreduce(handle_, data, count, MPI_DOUBLE, MPI_SUM);
}
void Communicator::allreduce_max(int64_t* data, size_t count) const {
  allreduce(handle_, data, count, MPI_INT64_T, MPI_MAX);
}

std::pair<int64_t, int64_t> Communicator::min_max(int64_t value) const {
  int64_t extremes[2] = {value, ~value};  // ~ reverses the order: the max of ~value is ~(the min of value)
  allreduce_max(extremes, 2);
  return {~extremes[1], extremes[0]};
}

void Communicator::broadcast(void* data, size_t bytes, int root) const {
  if (!handle_) return;
  char* p = static_cast<char*>(data);
  for (size_t done = 0; done < bytes; done += kMaxCount) {
    const int n = static_cast<int>(std::min(kMaxCount, bytes - done));
    check(MPI_Bcast(p + done, n, MPI_BYTE, root, handle_->comm), "MPI_Bcast");
  }
}

std::string Communicator::broadcast(const std::string& text, int root) const {
  if (!handle_) return text;
  uint64_t length = text.size();
  broadcast(&length, sizeof(length), root);
  std::string out = rank_ == root ? text : std::string(length, '\0');
  broadcast(out.data(), length, root);
  return out;
}

void Communicator::barrier() const {
  if (handle_) check(MPI_Barrier(handle_->comm), "MPI_Barrier");
}

void Communicator::abort(int exit_code) const {
  if (handle_) MPI_Abort(handle_->comm, exit_code);
  std::exit(exit_code);
}

void agree_on_error(const Communicator& comm, const std::string& error) {
  // FNV-1a of the message: equal digests on every rank say that every rank saw the same error.
  uint64_t digest = 1469598103934665603ull;
  for (unsigned char c : error) digest = (digest ^ c) * 1099511628211ull;
  const int64_t failed = error.empty() ? 0 : comm.rank() + 1, hash = static_cast<int64_t>(digest);
  // Maxima of the values and of their complements (~ reverses the order): the maximum and minimum of each.
  int64_t extremes[4] = {failed, ~failed, hash, ~hash};
  comm.allreduce_max(extremes, 4);
  if (extremes[0] == 0) return;  // no rank failed
  const bool every_rank_failed = ~extremes[1] > 0, alike = ~extremes[3] == extremes[2];
  if (every_rank_failed && alike)
    throw RanksAgreedError(error, RanksAgreedError::kEveryRank, comm.size(), comm.is_root());
  if (!error.empty()) throw RanksAgreedError(error, comm.rank(), comm.size(), true);
  // This rank had no error: it stops with the highest failing rank, which prints its own.
  const int failed_rank = static_cast<int>(extremes[0] - 1);
  throw RanksAgreedError("(printed by that rank)", failed_rank, comm.size(), false);
}

GradientAverager::GradientAverager(std::vector<NamedParameter> trainable, size_t bucket_bytes)
    : params_(std::move(trainable)) {
  const size_t per_bucket = std::max<size_t>(1, bucket_bytes / sizeof(float));
  size_t largest = 0, filled = 0;
  for (size_t k = params_.size(); k-- > 0;) {
    const size_t n = static_cast<size_t>(params_[k].second.value().numel());
    if (buckets_.empty() || (filled > 0 && filled + n > per_bucket)) {
      buckets_.emplace_back();
      filled = 0;
    }
    buckets_.back().push_back(k);
    filled += n;
    largest = std::max(largest, filled);
  }
  buffer_.resize(largest);
}

std::vector<int64_t> GradientAverager::defined_flags() const {
  std::vector<int64_t> flags(params_.size());
  for (size_t k = 0; k < params_.size(); ++k) flags[k] = params_[k].second.grad().defined() ? 1 : 0;
  return flags;
}

std::string GradientAverager::first_non_finite() const {
  for (const NamedParameter& p : params_) {
    const Tensor& g = p.second.grad();
    if (!g.defined()) continue;
    const float* data = g.data();
    for (int64_t i = 0; i < g.numel(); ++i)
      if (!std::isfinite(data[i])) return p.first;
  }
  return {};
}

void GradientAverager::sum(const Communicator& comm, const std::vector<int64_t>& defined_anywhere) {
  if (defined_anywhere.size() != params_.size())
    throw std::invalid_argument("GradientAverager::sum: one flag per parameter expected");
  const auto t0 = std::chrono::steady_clock::now();
  for (const std::vector<size_t>& bucket : buckets_) {
    size_t offset = 0;
    for (size_t k : bucket) {
      if (!defined_anywhere[k]) continue;
      Variable& v = params_[k].second;
      const size_t n = static_cast<size_t>(v.value().numel());
      if (v.grad().defined())
        std::memcpy(buffer_.data() + offset, v.grad().data(), n * sizeof(float));
      else
        std::fill(buffer_.data() + offset, buffer_.data() + offset + n, 0.f);
      offset += n;
    }
    if (offset == 0) continue;
    comm.allreduce_sum(buffer_.data(), offset);
    offset = 0;
    for (size_t k : bucket) {
      if (!defined_anywhere[k]) continue;
      Variable& v = params_[k].second;
      const size_t n = static_cast<size_t>(v.value().numel());
      // A fresh tensor: the old gradient may share storage with something else (accumulate_grad's rule).
      Tensor summed(v.value().shape());
      std::memcpy(summed.data(), buffer_.data() + offset, n * sizeof(float));
      v.mutable_grad() = std::move(summed);
      offset += n;
    }
  }
  seconds_last_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void broadcast_parameters(const Communicator& comm, const std::vector<NamedParameter>& params, int root) {
  if (comm.size() == 1) return;
  for (const NamedParameter& p : params) {
    Tensor value = p.second.value();
    comm.broadcast(value.data(), static_cast<size_t>(value.numel()) * sizeof(float), root);
  }
}

uint64_t parameter_digest(const std::vector<NamedParameter>& params) {
  uint64_t hash = 1469598103934665603ull;
  for (const NamedParameter& p : params) {
    const Tensor& value = p.second.value();
    const auto* bytes = reinterpret_cast<const unsigned char*>(value.data());
    const size_t n = static_cast<size_t>(value.numel()) * sizeof(float);
    for (size_t i = 0; i < n; ++i) hash = (hash ^ bytes[i]) * 1099511628211ull;
  }
  return hash;
}

}  // namespace affctx::train
