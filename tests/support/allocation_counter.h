// Counts every call of the global operator new in the binary that links
// allocation_counter.cpp (the zero-allocation tests and bench_sim).
#pragma once

namespace dentibot::test_support {

long heapAllocations();  // calls of operator new so far

}  // namespace dentibot::test_support
