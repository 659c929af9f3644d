// TBB opened at first use (docs/PIPELINE.md "TBB opened at first use"). The mocapz program
// defines the entry points of TBB's library that its TBB code calls (the tbb::detail::r1
// functions the headers' templates reach) and is linked with --as-needed, so libtbb is not
// among the libraries every command loads: each definition here opens it the first time one
// is called and calls its own. Loading it cost every command ≈ 0.4 ms (its relocations and
// its constructor's table), while extract, info, convert and view run no TBB work. A function
// the program comes to call that is not defined here is bound to libtbb by the linker as
// before, which brings the library back into every start: tests/cli_test.sh (the loader's
// log of extract and info) fails then.
#include <dlfcn.h>
#include <oneapi/tbb/detail/_exception.h>
#include <oneapi/tbb/detail/_small_object_pool.h>
#include <oneapi/tbb/detail/_task.h>
#include <oneapi/tbb/global_control.h>
#include <oneapi/tbb/task_arena.h>
#include <oneapi/tbb/task_group.h>
#include <oneapi/tbb/version.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <mutex>

#include "mocap/side_threads.hpp"
#include "exit_codes.hpp"

#ifndef MOCAPZ_TBB_LIBRARY
#error "MOCAPZ_TBB_LIBRARY: the shared TBB library the build found (src/CMakeLists.txt)"
#endif

namespace {

namespace d0 = tbb::detail::d0;
namespace d1 = tbb::detail::d1;

// The entry points, by their symbol names in libtbb (the names of the declarations below).
enum Entry {
  kAllocate,
  kAllocateWithData,
  kAllocateMemory,
  kAttach,
  kCacheAlignedAllocate,
  kCacheAlignedDeallocate,
  kCacheLineSize,
  kCreateControl,
  kDeallocateWithData,
  kDeallocateMemory,
  kDestroyControl,
  kDestroyContext,
  kExecute,
  kExecuteAndWait,
  kExecutionSlot,
  kActiveValue,
  kInitializeArena,
  kInitializeContext,
  kIsCancelled,
  kMaxConcurrency,
  kNotifyWaiters,
  kReset,
  kSpawn,
  kSubmit,
  kTerminate,
  kThrowException,
  kWait,
  kRuntimeVersion,
  kEntries
};
constexpr const char* kSymbol[kEntries] = {
    "_ZN3tbb6detail2r18allocateERPNS0_2d117small_object_poolEm",
    "_ZN3tbb6detail2r18allocateERPNS0_2d117small_object_poolEmRKNS2_14execution_dataE",
    "_ZN3tbb6detail2r115allocate_memoryEm",
    "_ZN3tbb6detail2r16attachERNS0_2d115task_arena_baseE",
    "_ZN3tbb6detail2r122cache_aligned_allocateEm",
    "_ZN3tbb6detail2r124cache_aligned_deallocateEPv",
    "_ZN3tbb6detail2r115cache_line_sizeEv",
    "_ZN3tbb6detail2r16createERNS0_2d114global_controlE",
    "_ZN3tbb6detail2r110deallocateERNS0_2d117small_object_poolEPvmRKNS2_14execution_dataE",
    "_ZN3tbb6detail2r117deallocate_memoryEPv",
    "_ZN3tbb6detail2r17destroyERNS0_2d114global_controlE",
    "_ZN3tbb6detail2r17destroyERNS0_2d118task_group_contextE",
    "_ZN3tbb6detail2r17executeERNS0_2d115task_arena_baseERNS2_13delegate_baseE",
    "_ZN3tbb6detail2r116execute_and_waitERNS0_2d14taskERNS2_18task_group_contextERNS2_12wait_contextES6_",
    "_ZN3tbb6detail2r114execution_slotEPKNS0_2d114execution_dataE",
    "_ZN3tbb6detail2r127global_control_active_valueEi",
    "_ZN3tbb6detail2r110initializeERNS0_2d115task_arena_baseE",
    "_ZN3tbb6detail2r110initializeERNS0_2d118task_group_contextE",
    "_ZN3tbb6detail2r128is_group_execution_cancelledERNS0_2d118task_group_contextE",
    "_ZN3tbb6detail2r115max_concurrencyEPKNS0_2d115task_arena_baseE",
    "_ZN3tbb6detail2r114notify_waitersEm",
    "_ZN3tbb6detail2r15resetERNS0_2d118task_group_contextE",
    "_ZN3tbb6detail2r15spawnERNS0_2d14taskERNS2_18task_group_contextE",
    "_ZN3tbb6detail2r16submitERNS0_2d14taskERNS2_18task_group_contextEPNS1_5arenaEm",
    "_ZN3tbb6detail2r19terminateERNS0_2d115task_arena_baseE",
    "_ZN3tbb6detail2r115throw_exceptionENS0_2d012exception_idE",
    "_ZN3tbb6detail2r14waitERNS0_2d112wait_contextERNS2_18task_group_contextE",
    "TBB_runtime_version",
};

void* g_entry[kEntries];
std::atomic<bool> g_loaded{false};

[[noreturn]] void cannot_load(const char* what) {
  std::fprintf(stderr, "mocapz: internal error: cannot use TBB (%s): %s\n", MOCAPZ_TBB_LIBRARY, what);
  std::fflush(stderr);
  _exit(mocapz::exit_code::kInternal);
}

// Every entry point resolved at once, so a library without one fails at its first use,
// whichever function that is.
void load() {
  static std::once_flag once;
  std::call_once(once, [] {
    // RTLD_GLOBAL: as if linked (its symbols are the process's TBB, for anything else that looks).
    void* library = dlopen(MOCAPZ_TBB_LIBRARY, RTLD_NOW | RTLD_GLOBAL);
    if (library == nullptr) cannot_load(dlerror());
    for (int e = 0; e < kEntries; ++e)
      if ((g_entry[e] = dlsym(library, kSymbol[e])) == nullptr) cannot_load(kSymbol[e]);
    g_loaded.store(true, std::memory_order_release);
  });
}

template <Entry E, typename Function>
Function* entry() {
  if (!g_loaded.load(std::memory_order_acquire)) load();
  return reinterpret_cast<Function*>(g_entry[E]);
}

}  // namespace

namespace tbb::detail::r1 {

void* allocate(d1::small_object_pool*& pool, std::size_t bytes) {
  return entry<kAllocate, void*(d1::small_object_pool*&, std::size_t)>()(pool, bytes);
}
void* allocate(d1::small_object_pool*& pool, std::size_t bytes, const d1::execution_data& ed) {
  return entry<kAllocateWithData, void*(d1::small_object_pool*&, std::size_t, const d1::execution_data&)>()(pool, bytes, ed);
}
void* allocate_memory(std::size_t bytes) { return entry<kAllocateMemory, void*(std::size_t)>()(bytes); }
bool attach(d1::task_arena_base& arena) { return entry<kAttach, bool(d1::task_arena_base&)>()(arena); }
void* cache_aligned_allocate(std::size_t bytes) { return entry<kCacheAlignedAllocate, void*(std::size_t)>()(bytes); }
void cache_aligned_deallocate(void* p) { entry<kCacheAlignedDeallocate, void(void*)>()(p); }
std::size_t cache_line_size() { return entry<kCacheLineSize, std::size_t()>()(); }
void create(d1::global_control& control) { entry<kCreateControl, void(d1::global_control&)>()(control); }
void deallocate(d1::small_object_pool& pool, void* p, std::size_t bytes, const d1::execution_data& ed) {
  entry<kDeallocateWithData, void(d1::small_object_pool&, void*, std::size_t, const d1::execution_data&)>()(pool, p, bytes, ed);
}
void deallocate_memory(void* p) { entry<kDeallocateMemory, void(void*)>()(p); }
void destroy(d1::global_control& control) { entry<kDestroyControl, void(d1::global_control&)>()(control); }
void destroy(d1::task_group_context& context) { entry<kDestroyContext, void(d1::task_group_context&)>()(context); }
void execute(d1::task_arena_base& arena, d1::delegate_base& work) {
  entry<kExecute, void(d1::task_arena_base&, d1::delegate_base&)>()(arena, work);
}
void execute_and_wait(d1::task& t, d1::task_group_context& t_ctx, d1::wait_context& wait, d1::task_group_context& w_ctx) {
  entry<kExecuteAndWait, void(d1::task&, d1::task_group_context&, d1::wait_context&, d1::task_group_context&)>()(t, t_ctx, wait, w_ctx);
}
// Asked before TBB is loaded, what TBB itself answers then: no thread has its thread data yet,
// so none is in an arena (a slot is only asked with execution data inside TBB's work).
d1::slot_id execution_slot(const d1::execution_data* ed) {
  if (ed == nullptr && !g_loaded.load(std::memory_order_acquire)) return d1::slot_id(-1);
  return entry<kExecutionSlot, d1::slot_id(const d1::execution_data*)>()(ed);
}
// Likewise: no global_control exists yet (creating one loads TBB), so the parallelism allowed
// is TBB's default, one thread per CPU of the process's affinity mask.
std::size_t global_control_active_value(int parameter) {
  if (parameter == d1::global_control::max_allowed_parallelism && !g_loaded.load(std::memory_order_acquire))
    return static_cast<std::size_t>(mocapz::usable_cpus());
  return entry<kActiveValue, std::size_t(int)>()(parameter);
}
void initialize(d1::task_arena_base& arena) { entry<kInitializeArena, void(d1::task_arena_base&)>()(arena); }
void initialize(d1::task_group_context& context) { entry<kInitializeContext, void(d1::task_group_context&)>()(context); }
bool is_group_execution_cancelled(d1::task_group_context& context) {
  return entry<kIsCancelled, bool(d1::task_group_context&)>()(context);
}
int max_concurrency(const d1::task_arena_base* arena) { return entry<kMaxConcurrency, int(const d1::task_arena_base*)>()(arena); }
void notify_waiters(std::uintptr_t wait_context) { entry<kNotifyWaiters, void(std::uintptr_t)>()(wait_context); }
void reset(d1::task_group_context& context) { entry<kReset, void(d1::task_group_context&)>()(context); }
void spawn(d1::task& t, d1::task_group_context& context) { entry<kSpawn, void(d1::task&, d1::task_group_context&)>()(t, context); }
void submit(d1::task& t, d1::task_group_context& context, arena* a, std::uintptr_t as_critical) {
  entry<kSubmit, void(d1::task&, d1::task_group_context&, arena*, std::uintptr_t)>()(t, context, a, as_critical);
}
void terminate(d1::task_arena_base& arena) { entry<kTerminate, void(d1::task_arena_base&)>()(arena); }
void throw_exception(d0::exception_id id) {
  entry<kThrowException, void(d0::exception_id)>()(id);
  __builtin_unreachable();  // (it throws)
}
void wait(d1::wait_context& wait_context, d1::task_group_context& context) {
  entry<kWait, void(d1::wait_context&, d1::task_group_context&)>()(wait_context, context);
}

}  // namespace tbb::detail::r1

// (`mocapz --version` says which TBB it runs with.)
extern "C" const char* TBB_runtime_version() { return entry<kRuntimeVersion, const char*()>()(); }
