// Fast Downward as an external planner: found on PATH, run as a child process in a work directory, its exit
// code read by the driver's documented meaning (driver/returncodes.py): 0-3 a plan was written, 10 and 11 the
// task is proven unsolvable, 12 the search ended without a plan, 20-24 out of memory or time.
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <regex>

#include "pddl/pddl.h"

namespace affctx::pddl {

namespace fs = std::filesystem;

std::optional<fs::path> find_fast_downward() {
  const char* path = std::getenv("PATH");
  if (!path) return std::nullopt;
  std::vector<fs::path> dirs;
  for (const char* p = path;;) {
    const char* end = std::strchr(p, ':');
    const std::string dir(p, end ? end : p + std::strlen(p));
    dirs.emplace_back(dir.empty() ? "." : dir);
    if (!end) break;
    p = end + 1;
  }
  for (const char* name : {"fast-downward.py", "fast-downward"}) {
    for (const fs::path& dir : dirs) {
      const fs::path candidate = dir / name;
      std::error_code ec;
      if (fs::is_regular_file(candidate, ec) && ::access(candidate.c_str(), X_OK) == 0) return candidate;
    }
  }
  return std::nullopt;
}

namespace {

struct ChildResult {
  int exit_code = -1;  // -1 when killed by a signal
  int signal = 0;
  std::string output;  // stdout and stderr together
};

// Runs argv[0] (a path, or a name looked up on PATH) with argv in `dir`, collecting its output; no shell, so
// no quoting of the paths is needed.
ChildResult run_child(const std::vector<std::string>& argv, const fs::path& dir) {
  int pipe_fds[2];
  if (::pipe(pipe_fds) != 0) throw std::runtime_error(std::string("fast-downward: pipe failed: ") + std::strerror(errno));
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(pipe_fds[0]);
    ::close(pipe_fds[1]);
    throw std::runtime_error(std::string("fast-downward: fork failed: ") + std::strerror(errno));
  }
  if (pid == 0) {
    ::close(pipe_fds[0]);
    ::dup2(pipe_fds[1], STDOUT_FILENO);
    ::dup2(pipe_fds[1], STDERR_FILENO);
    ::close(pipe_fds[1]);
    if (::chdir(dir.c_str()) != 0) {
      const std::string m = "cannot enter " + dir.string() + ": " + std::strerror(errno) + "\n";
      (void)!::write(STDERR_FILENO, m.data(), m.size());
      ::_exit(127);
    }
    ::execvp(args[0], args.data());
    const std::string m = "cannot execute " + argv[0] + ": " + std::strerror(errno) + "\n";
    (void)!::write(STDERR_FILENO, m.data(), m.size());
    ::_exit(127);
  }
  ::close(pipe_fds[1]);
  ChildResult r;
  char buffer[4096];
  while (true) {
    const ssize_t n = ::read(pipe_fds[0], buffer, sizeof buffer);
    if (n > 0) r.output.append(buffer, size_t(n));
    else if (n == 0 || errno != EINTR) break;
  }
  ::close(pipe_fds[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (WIFEXITED(status)) r.exit_code = WEXITSTATUS(status);
  else if (WIFSIGNALED(status)) r.signal = WTERMSIG(status);
  return r;
}

std::string tail(const std::string& output, size_t chars = 2000) {
  return output.size() <= chars ? output : "..." + output.substr(output.size() - chars);
}

// The last "<label> N" number in the output (the search prints its statistics at the end).
std::optional<double> last_number(const std::string& output, const std::string& pattern) {
  const std::regex re(pattern);
  std::optional<double> value;
  for (auto it = std::sregex_iterator(output.begin(), output.end(), re); it != std::sregex_iterator(); ++it)
    value = std::stod((*it)[1].str());
  return value;
}

// sas_plan, or for anytime configurations the last of sas_plan.1, sas_plan.2, ...
std::optional<fs::path> plan_file(const fs::path& dir) {
  if (fs::exists(dir / "sas_plan")) return dir / "sas_plan";
  std::optional<fs::path> last;
  for (int k = 1; fs::exists(dir / ("sas_plan." + std::to_string(k))); ++k) last = dir / ("sas_plan." + std::to_string(k));
  return last;
}

}  // namespace

SearchResult run_fast_downward(const fs::path& executable, const fs::path& domain, const fs::path& problem,
                               const std::string& search, const fs::path& work_dir) {
  fs::create_directories(work_dir);
  // A plan left by an earlier run must not pass for this run's.
  std::error_code ec;
  fs::remove(work_dir / "sas_plan", ec);
  for (int k = 1; fs::remove(work_dir / ("sas_plan." + std::to_string(k)), ec); ++k) {
  }
  // Driver options (an alias) go before the task files, search options after them. A name without
  // parentheses, like "lama-first", is an alias; anything else a search expression.
  const bool alias = search.find('(') == std::string::npos;
  // A bare name is looked up on PATH (execvp); a path is made absolute, since the child runs in work_dir.
  std::vector<std::string> argv{executable.has_parent_path() ? fs::absolute(executable).string() : executable.string()};
  if (alias) argv.insert(argv.end(), {"--alias", search});
  argv.push_back(fs::absolute(domain).string());
  argv.push_back(fs::absolute(problem).string());
  if (!alias) argv.insert(argv.end(), {"--search", search});

  const auto start = std::chrono::steady_clock::now();
  const ChildResult child = run_child(argv, work_dir);
  SearchResult r;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  r.planner = "fast-downward " + search;
  if (auto n = last_number(child.output, R"(Expanded (\d+) state)")) r.expanded = size_t(*n);
  if (auto n = last_number(child.output, R"(Generated (\d+) state)")) r.generated = size_t(*n);
  if (auto s = last_number(child.output, R"(Search time: ([0-9.]+)s)")) r.seconds = *s;

  const std::string who = "fast-downward (" + executable.string() + ")";
  if (child.exit_code < 0)
    throw std::runtime_error(who + " was killed by signal " + std::to_string(child.signal) + "; its output ends:\n" +
                             tail(child.output));
  const int code = child.exit_code;
  if (code >= 0 && code <= 3) {  // 1-3: an anytime search found a plan before running out of memory or time
    const auto file = plan_file(work_dir);
    if (!file)
      throw std::runtime_error(who + " exited with " + std::to_string(code) + " but wrote no plan in " +
                               work_dir.string() + "; its output ends:\n" + tail(child.output));
    r.plan = read_plan(*file);
    r.status = SearchStatus::kSolved;
    return r;
  }
  if (code == 10 || code == 11) {
    r.status = SearchStatus::kUnsolvable;
    r.message = code == 10 ? "fast-downward: the translator proved the task unsolvable (exit 10)"
                           : "fast-downward: the search proved the task unsolvable (exit 11)";
    return r;
  }
  if (code == 12) {
    // "Search ended without a solution": a proof only when a complete search says it exhausted the space.
    const bool exhausted = child.output.find("Completely explored state space") != std::string::npos;
    r.status = exhausted ? SearchStatus::kUnsolvable : SearchStatus::kLimit;
    r.message = exhausted ? "fast-downward: completely explored the state space, no solution (exit 12)"
                          : "fast-downward: the search ended without a solution, nothing proven (exit 12)";
    return r;
  }
  if (code >= 20 && code <= 24) {
    static const char* kWhy[] = {"translator out of memory", "translator out of time", "search out of memory",
                                 "search out of time", "search out of memory and time"};
    r.status = SearchStatus::kLimit;
    r.message = std::string("fast-downward: ") + kWhy[code - 20] + " (exit " + std::to_string(code) + ")";
    return r;
  }
  throw std::runtime_error(who + " failed with exit code " + std::to_string(code) + "; its output ends:\n" +
                           tail(child.output));
}

}  // namespace affctx::pddl
