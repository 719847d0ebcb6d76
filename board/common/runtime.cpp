// The few C/C++ runtime hooks a freestanding image needs, written so that nothing pulls in
// the heap, stdio or exception unwinding.
#include <cstddef>
#include <cstdint>

extern "C" {
void* __dso_handle = nullptr;

// A pure virtual call is a programming error: stop.
void __cxa_pure_virtual() {
  for (;;) {
  }
}

// Static destructors are never run on a microcontroller (main never returns).
int __cxa_atexit(void (*)(void*), void*, void*) { return 0; }
int atexit(void (*)()) { return 0; }

// Library code that would abort (e.g. a failed assert in a dependency): stop.
void abort() {
  for (;;) {
  }
}
}

// No heap on target: nothing here defines malloc or operator new, and tools/image-report
// fails the build's check if either appears in an image's symbol table.
