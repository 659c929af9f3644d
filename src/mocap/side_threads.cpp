#include "mocap/side_threads.hpp"

#include <pthread.h>
#include <sched.h>

#include <algorithm>
#include <exception>
#include <vector>

namespace mocapz {
namespace {

struct SidePart {
  const std::function<void(int)>* part = nullptr;
  int index = 0;
  std::exception_ptr failure;
  pthread_t thread{};
  bool started = false;
};

void* run_side_part(void* p) {
  auto* side = static_cast<SidePart*>(p);
  try {
    (*side->part)(side->index);
  } catch (...) {
    side->failure = std::current_exception();
  }
  return nullptr;
}

}  // namespace

int usable_cpus() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) != 0) return 1;
  return CPU_COUNT(&set) > 0 ? CPU_COUNT(&set) : 1;
}

int side_parts(long long units, long long per_part, int allowed) {
  const long long by_work = per_part > 0 ? units / per_part : 1;
  const long long parts = std::min<long long>({by_work, static_cast<long long>(allowed), static_cast<long long>(usable_cpus())});
  return parts > 1 ? static_cast<int>(parts) : 1;
}

void run_beside(int parts, const std::function<void(int)>& part) {
  if (parts <= 1) {
    if (parts == 1) part(0);
    return;
  }
  // The side threads' CPUs: this thread's, less the one it is on now (if it has others).
  cpu_set_t others;
  CPU_ZERO(&others);
  const bool masked = sched_getaffinity(0, sizeof others, &others) == 0;
  const int here = sched_getcpu();
  if (masked && here >= 0 && here < CPU_SETSIZE && CPU_COUNT(&others) > 1) CPU_CLR(here, &others);
  pthread_attr_t attributes;
  const bool attributed = pthread_attr_init(&attributes) == 0;
  if (attributed && masked) pthread_attr_setaffinity_np(&attributes, sizeof others, &others);
  std::vector<SidePart> sides(static_cast<std::size_t>(parts));
  for (int p = 0; p < parts; ++p) {
    SidePart& side = sides[static_cast<std::size_t>(p)];
    side.part = &part;
    side.index = p;
    if (p > 0) side.started = pthread_create(&side.thread, attributed ? &attributes : nullptr, run_side_part, &side) == 0;
  }
  if (attributed) pthread_attr_destroy(&attributes);
  run_side_part(&sides[0]);
  for (int p = 1; p < parts; ++p) {
    SidePart& side = sides[static_cast<std::size_t>(p)];
    if (side.started)
      pthread_join(side.thread, nullptr);
    else
      run_side_part(&side);
  }
  for (const SidePart& side : sides)
    if (side.failure) std::rethrow_exception(side.failure);
}

}  // namespace mocapz
