#pragma once
#include <cstdint>

namespace board {

// Every wait for a hardware flag is a bounded loop: after max_polls reads the driver gives up
// and reports a timeout instead of hanging.  The optional hook runs between two reads; on the
// host a test uses it to play the hardware (set the ready bit after n polls, or never).
struct PollHook {
  void (*fn)(void* context) = nullptr;
  void* context = nullptr;
};

template <typename Done>
bool WaitUntil(Done done, uint32_t max_polls, const PollHook& hook) {
  for (uint32_t i = 0; i < max_polls; ++i) {
    if (done()) return true;
    if (hook.fn != nullptr) hook.fn(hook.context);
  }
  return done();
}

}  // namespace board
