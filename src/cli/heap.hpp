// Process-wide heap set-up for the command-line tool (see heap.cpp for why).
#pragma once

namespace mocapz::cli {

// Backs the main malloc heap and blocks of 4 MiB or more by transparent huge pages (fewer page
// faults), one arena per hardware thread. Call first thing in main(), before any thread starts. Harmless where
// huge pages are off or malloc is not glibc's (sanitizer builds): then it changes nothing.
void back_heap_with_huge_pages();

}  // namespace mocapz::cli
