// Linked into every program of an AddressSanitizer build (CMakeLists.txt, AFFCTX_SANITIZE). A process that mpirun
// started (Open MPI puts OMPI_COMM_WORLD_SIZE in its environment) records each allocation's stack with the slow,
// DWARF-based unwinder. Open MPI's libraries and plugins are built without frame pointers, so the fast unwinder
// stops in their first frame, and LeakSanitizer's reports of what Open MPI keeps past MPI_Finalize would name no
// module that tests/sanitize/lsan.supp could match. Every other process keeps the fast unwinder: the slow one makes
// a malloc-heavy test about six times slower. ASAN_OPTIONS from the environment still override these defaults.
#include <fcntl.h>
#include <sys/syscall.h>
#include <unistd.h>

namespace {

// Whether the process's environment holds `name`=...: read from /proc/self/environ with raw system calls, since
// the ASan runtime asks for its defaults before the C library has set up `environ` (getenv() sees nothing yet),
// before its own interceptors work, and before the shadow memory that instrumented code writes exists.
__attribute__((no_sanitize("address", "undefined"))) bool environment_has(const char* name) {
  const int fd = static_cast<int>(::syscall(SYS_openat, AT_FDCWD, "/proc/self/environ", O_RDONLY | O_CLOEXEC));
  if (fd < 0) return false;
  char buffer[4096];
  size_t matched = 0;       // how many characters of `name=` the current entry has matched so far
  bool entry_start = true;  // the next character begins an entry
  bool found = false;
  ssize_t got;
  while (!found && (got = ::syscall(SYS_read, fd, buffer, sizeof buffer)) > 0) {
    for (ssize_t i = 0; i < got && !found; ++i) {
      const char c = buffer[i];
      if (c == '\0') {
        entry_start = true;
        matched = 0;
        continue;
      }
      if (entry_start || matched > 0) {
        const char want = name[matched] != '\0' ? name[matched] : '=';
        if (c == want) {
          found = name[matched] == '\0';
          ++matched;
        } else {
          matched = 0;
        }
        entry_start = false;
      }
    }
  }
  ::syscall(SYS_close, fd);
  return found;
}

}  // namespace

extern "C" __attribute__((visibility("default"), used, no_sanitize("address", "undefined"))) const char*
__asan_default_options() {
  return environment_has("OMPI_COMM_WORLD_SIZE") ? "fast_unwind_on_malloc=0" : "";
}
