// One piece of work split over the calling thread and short-lived threads beside it, for a
// process where no TBB worker runs yet (a one-motion `mocapz extract`): TBB's first parallel
// loop costs more there than the motion's runs take (docs/PIPELINE.md "The extract command on
// two cores"). The side threads may run only on the process's CPUs other than the caller's
// at the moment: a thread the kernel places on its creator's CPU waited there for milliseconds
// on the VMs measured, while its creator did the other half.
#pragma once
#include <functional>
#include <string>
#include <vector>

namespace mocapz {

// The CPUs this thread may run on (its affinity mask), at least 1.
int usable_cpus();

// How many parts `units` of work make with at least `per_part` units each, at most one per
// usable CPU and at most `allowed`: 1 or more.
int side_parts(long long units, long long per_part, int allowed);

// Calls part(0) … part(parts − 1), each once: part 0 on the calling thread, the others on
// side threads (on the calling thread, after its own part, if a thread cannot be started).
// Returns when all are done; the first part (by index) that threw has its exception
// rethrown. The parts must be independent: the order they run in is unspecified.
void run_beside(int parts, const std::function<void(int part)>& part);

// Appends to `out` what piece(text, from, to) appends for the items [0, count), cut into
// `parts` contiguous ranges made beside each other (run_beside) and appended in order: the
// text of one piece(out, 0, count), made on `parts` threads.
template <typename Piece>
void append_in_parts(std::string& out, int count, int parts, const Piece& piece) {
  if (parts <= 1 || count < parts) return piece(out, 0, count);
  std::vector<std::string> later(static_cast<std::size_t>(parts - 1));
  run_beside(parts, [&](int p) {
    const auto bound = [&](int q) { return static_cast<int>(static_cast<long long>(count) * q / parts); };
    piece(p == 0 ? out : later[static_cast<std::size_t>(p - 1)], bound(p), bound(p + 1));
  });
  for (const std::string& text : later) out += text;
}

}  // namespace mocapz
