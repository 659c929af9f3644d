// Process-wide heap set-up for the command-line tool (see heap.cpp for why).
#pragma once

namespace mocapz::cli {

// Backs the main malloc heap and blocks of 4 MiB or more by transparent huge pages (fewer page
// faults), one arena per hardware thread. Call first thing in main(), before any thread starts. Harmless where
// huge pages are off or malloc is not glibc's (sanitizer builds): then it changes nothing.
void back_heap_with_huge_pages();

// For a command that decodes one motion at a time (extract, view): every thread allocates from
// the main heap, so a side thread's scratch (codec/side_threads.hpp) is in huge pages too,
// not in an arena of its own faulted in 4 KiB pages. Not for the encoder, whose threads
// allocate per frame and would queue on the one lock. Call before any other thread starts.
void share_main_heap();

}  // namespace mocapz::cli
