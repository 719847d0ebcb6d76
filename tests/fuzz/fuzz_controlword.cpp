// CiA 402 controlword handling: any sequence of controlwords moves the drive only along the
// diagram's edges, one per word (3 + 4 being the one two-edge step CiA 402 defines), and a
// refused word never changes the state.
#include "firmware/canopen/cia402.hpp"
#include "tests/fuzz/fuzz_support.hpp"

namespace {
using S = canopen::Cia402State;
bool Edge(S a, S b) {
  switch (a) {
    case S::kSwitchOnDisabled: return b == S::kReadyToSwitchOn;
    case S::kReadyToSwitchOn:  // Operation enabled: CiA 402's transitions 3 + 4 in one word
      return b == S::kSwitchedOn || b == S::kSwitchOnDisabled || b == S::kOperationEnabled;
    case S::kSwitchedOn:
      return b == S::kOperationEnabled || b == S::kReadyToSwitchOn || b == S::kSwitchOnDisabled;
    case S::kOperationEnabled:
      return b == S::kSwitchedOn || b == S::kReadyToSwitchOn || b == S::kSwitchOnDisabled ||
             b == S::kQuickStopActive;
    case S::kQuickStopActive: return b == S::kSwitchOnDisabled || b == S::kOperationEnabled;
    case S::kFault: return b == S::kSwitchOnDisabled;
    default: return false;
  }
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  fuzz::Reader r{data, size};
  S s = static_cast<S>(r.U8() & 7);
  uint16_t prev = 0;
  while (!r.Empty()) {
    const uint16_t cw = r.U16();
    if ((r.U8() & 0x0F) == 0) s = S::kFault;  // a fault may strike between any two words
    const canopen::Cia402Step st = canopen::Cia402Apply(s, cw, prev);
    if (st.refused) FUZZ_REQUIRE(st.next == s);
    if (st.next != s) FUZZ_REQUIRE(Edge(s, st.next) && st.transition != 0);
    FUZZ_REQUIRE(canopen::Cia402FromStatusword(canopen::Cia402StateBits(st.next)) == st.next);
    s = st.next;
    prev = cw;
  }
  return 0;
}
