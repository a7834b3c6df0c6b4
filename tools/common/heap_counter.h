// Counts every call of the global operator new in a binary that links
// heap_counter.cpp (the zero-allocation tests, bench_sim, and
// dentibot-experiments for its soak): in the whole process and in the
// calling thread. Not linked into a sanitizer build, whose runtime
// replaces operator new itself.
#pragma once

namespace dentibot::tools {

long heapAllocations();        // calls of operator new so far, every thread
long threadHeapAllocations();  // calls of operator new so far in this thread

}  // namespace dentibot::tools
