// Linked into every program of an AddressSanitizer build (CMakeLists.txt, AFFCTX_SANITIZE). A process that mpirun
// started (Open MPI puts OMPI_COMM_WORLD_SIZE in its environment) records each allocation's stack with the slow,
// DWARF-based unwinder. Open MPI's libraries and plugins are built without frame pointers, so the fast unwinder
// stops in their first frame, and LeakSanitizer's reports of what Open MPI keeps past MPI_Finalize would name no
// module that tests/sanitize/lsan.supp could match. Every other process keeps the fast unwinder: the slow one makes
// a malloc-heavy test about six times slower. ASAN_OPTIONS from the environment still override these defaults.
#include <cstdlib>

extern "C" __attribute__((visibility("default"), used)) const char* __asan_default_options() {
  return std::getenv("OMPI_COMM_WORLD_SIZE") != nullptr ? "fast_unwind_on_malloc=0" : "";
}
