// affctx train --config C.yaml [--out DIR] [--resume] [--set k=v ...] [--ranks N]
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <thread>

#include "apps/command.h"
#include "train/distributed.h"
#include "train/trainer.h"

namespace affctx::apps {
namespace {

struct TrainArgs {
  std::string config;
  std::string out;
  bool resume = false;
  int64_t stop_after = 0;
  int ranks = 1;
  std::vector<std::string> set;
};

// The mpirun command that runs this same training on `ranks` ranks of this machine, each with
// OMP_NUM_THREADS threads (the caller's, else the cores shared out: one each on a 2-core machine with 2 ranks).
std::vector<std::string> mpirun_command(const TrainArgs& args) {
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  const char* threads_env = std::getenv("OMP_NUM_THREADS");
  const std::string threads =
      threads_env && *threads_env ? std::string(threads_env) : std::to_string(std::max(1u, cores / args.ranks));
  // -q: mpirun's own banners ("Primary job terminated normally, but 1 process returned a non-zero exit code", the
  // MPI_ABORT notice) would repeat an error the ranks have printed; the exit code stays the ranks'. It also hides
  // mpirun's launch errors (not enough slots): the command is printed, to be rerun without -q.
  std::vector<std::string> cmd{"mpirun", "-q", "-np", std::to_string(args.ranks)};
  if (::geteuid() == 0) cmd.push_back("--allow-run-as-root");
  if (static_cast<unsigned>(args.ranks) > cores) cmd.push_back("--oversubscribe");
  // One thread per rank: each rank pinned to a core of its own; more threads: let them spread.
  if (threads != "1") cmd.insert(cmd.end(), {"--bind-to", "none"});
  cmd.insert(cmd.end(), {"-x", "OMP_NUM_THREADS=" + threads});
  char self[4096];
  const ssize_t n = ::readlink("/proc/self/exe", self, sizeof(self) - 1);
  cmd.push_back(n > 0 ? std::string(self, static_cast<size_t>(n)) : std::string("affctx"));
  cmd.insert(cmd.end(), {"train", "--config", args.config});
  if (!args.out.empty()) cmd.insert(cmd.end(), {"--out", args.out});
  if (args.resume) cmd.push_back("--resume");
  if (args.stop_after > 0) cmd.insert(cmd.end(), {"--stop-after", std::to_string(args.stop_after)});
  for (const std::string& s : args.set) cmd.insert(cmd.end(), {"--set", s});
  return cmd;
}

[[noreturn]] void exec_mpirun(const TrainArgs& args) {
  const std::vector<std::string> cmd = mpirun_command(args);
  std::cout << "affctx train: starting " << args.ranks << " ranks:";
  for (const std::string& part : cmd) std::cout << " " << part;
  std::cout << std::endl;
  std::vector<char*> argv;
  for (const std::string& part : cmd) argv.push_back(const_cast<char*>(part.c_str()));
  argv.push_back(nullptr);
  ::execvp("mpirun", argv.data());
  throw std::runtime_error("train --ranks " + std::to_string(args.ranks) + ": cannot start mpirun (" +
                           std::strerror(errno) + "): install Open MPI (apt-get install openmpi-bin, or "
                           "scripts/install_deps.sh), or start it yourself: mpirun -np N affctx train ...");
}

// The config with --set and --out, read as every rank reads it (the launcher reads it first, to report a bad key
// once, before any rank starts).
train::Experiment load_training(const TrainArgs& args) {
  std::vector<std::string> overrides = args.set;
  if (!args.out.empty()) overrides.push_back("output_dir=" + args.out);
  return train::load_experiment(args.config, overrides);
}

// One write, so that ranks failing at once print whole lines, not interleaved pieces.
void print_whole_line(const std::string& line) {
  std::cerr.write(line.data(), static_cast<std::streamsize>(line.size())).flush();
}

void train_here(const TrainArgs& args) {
  train::DistributedSession session;
  const train::Communicator& world = train::Communicator::world();
  try {
    std::optional<train::Experiment> loaded;
    train::run_agreed(world, [&] {
      if (args.ranks > 1 && args.ranks != world.size())
        throw std::runtime_error("train --ranks " + std::to_string(args.ranks) + ": this job has " +
                                 std::to_string(world.size()) + " ranks (leave --ranks out under mpirun)");
      loaded = load_training(args);
    });
    const train::Experiment& experiment = *loaded;
    if (world.is_root())
      std::cout << "affctx train: " << experiment.name << " -> " << experiment.output_dir.string()
                << (world.size() > 1 ? " on " + std::to_string(world.size()) + " ranks" : std::string()) << "\n";
    train::TrainOptions options;
    options.resume = args.resume;
    options.stop_after = args.stop_after;
    options.program_version = AFFCTX_VERSION;
    const train::TrainResult r = train::run_training(experiment, options);
    if (!world.is_root()) return;
    std::cout << "iterations " << r.iterations << "/" << r.total_iterations << " in " << r.seconds << " s ("
              << r.images_per_second << " images/s over " << r.ranks << " rank(s), effective batch "
              << r.effective_batch << "), peak memory " << r.peak_rss_bytes / (1 << 20) << " MiB";
    if (r.ranks > 1)
      std::cout << "\nrank 0: forward and backward " << r.compute_seconds << " s, waiting for the slowest rank "
                << r.wait_seconds << " s, gradient allreduce " << r.allreduce_seconds << " s";
    std::cout << "\nloss curve: " << (experiment.output_dir / "loss.png").string() << "\n";
  } catch (const train::RanksAgreedError& e) {
    if (world.size() == 1) throw;
    // Every rank stops with it and leaves MPI normally (the session's MPI_Finalize); it is printed once per cause.
    if (e.reported_here()) print_whole_line("affctx: " + std::string(e.what()) + "\n");
    throw CLI::RuntimeError(1);  // printed already: main exits 1 without a word more
  } catch (const std::exception& e) {
    if (world.size() == 1) throw;
    // Only this rank saw it: the others wait in a collective, so the whole job is ended from here.
    print_whole_line("affctx: error on rank " + std::to_string(world.rank()) + " of " +
                     std::to_string(world.size()) + ": " + e.what() + "; stopping every rank\n");
    world.abort(1);
  }
}

Registration train_command("train", "Train an AffContext variant from a YAML config (checkpoints, resume, curves)",
                           [](CLI::App& sub) {
  auto args = std::make_shared<TrainArgs>();
  sub.add_option("--config,-c", args->config, "experiment config, e.g. configs/affcontext_cpu.yaml")
      ->required()->check(CLI::ExistingFile);
  sub.add_option("--out,-o", args->out, "output directory (default: output_dir of the config, or runs/<config name>)");
  sub.add_flag("--resume", args->resume, "continue from the newest readable checkpoint in the output directory");
  sub.add_option("--set", args->set, "override a config key, e.g. --set solver.lr=0.0005 (repeatable)");
  sub.add_option("--stop-after", args->stop_after, "stop with a checkpoint after N iterations of this invocation");
  sub.add_option("--ranks", args->ranks,
                 "data-parallel ranks on this machine: starts mpirun -np N (one thread each unless OMP_NUM_THREADS "
                 "says otherwise); the effective batch is N x solver.ims_per_batch (docs/design/training.md)")
      ->check(CLI::Range(1, 4096));
  sub.callback([args] {
    if (args->ranks > 1 && !train::launched_by_mpi()) {
      load_training(*args);  // a config error is printed here, once, with no rank started
      exec_mpirun(*args);
    }
    train_here(*args);
  });
});

}  // namespace
}  // namespace affctx::apps
