#pragma once
#include <cstdint>

namespace alloc_counter {
// Starts/stops counting heap calls made by any thread of the process.
void Arm();
void Disarm();
uint64_t Allocations();  // malloc, calloc, realloc, memalign family, operator new
uint64_t Frees();
void ResetCounts();
}  // namespace alloc_counter
