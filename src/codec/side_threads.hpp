// One piece of work split over the calling thread and short-lived threads beside it, for a
// process where no TBB worker runs yet (a one-motion `mocapz extract`): TBB's first parallel
// loop costs more there than the motion's runs take (docs/PIPELINE.md "The extract command on
// two cores"). The side threads may run only on the process's CPUs other than the caller's
// at the moment: a thread the kernel places on its creator's CPU waited there for milliseconds
// on the VMs measured, while its creator did the other half.
#pragma once
#include <functional>

namespace mocapz::codec {

// The CPUs this thread may run on (its affinity mask), at least 1.
int usable_cpus();

// Calls part(0) … part(parts − 1), each once: part 0 on the calling thread, the others on
// side threads (on the calling thread, after its own part, if a thread cannot be started).
// Returns when all are done; the first part (by index) that threw has its exception
// rethrown. The parts must be independent: the order they run in is unspecified.
void run_beside(int parts, const std::function<void(int part)>& part);

}  // namespace mocapz::codec
