// Cortex-M4F reset and vector table, shared by the STM32F4 and mps2-an386 images.
// The linker script provides the symbols below; each board's file provides main() and any
// interrupt handlers it uses (they override the weak defaults by name).
#include <cstdint>

extern "C" {
extern uint32_t _estack;
extern uint32_t _sidata, _sdata, _edata, _sbss, _ebss;
extern void (*__init_array_start[])();
extern void (*__init_array_end[])();
int main();

void Reset_Handler();
void Default_Handler();
void NMI_Handler() __attribute__((weak, alias("Default_Handler")));
void HardFault_Handler() __attribute__((weak, alias("Default_Handler")));
void MemManage_Handler() __attribute__((weak, alias("Default_Handler")));
void BusFault_Handler() __attribute__((weak, alias("Default_Handler")));
void UsageFault_Handler() __attribute__((weak, alias("Default_Handler")));
void SVC_Handler() __attribute__((weak, alias("Default_Handler")));
void DebugMon_Handler() __attribute__((weak, alias("Default_Handler")));
void PendSV_Handler() __attribute__((weak, alias("Default_Handler")));
void SysTick_Handler() __attribute__((weak, alias("Default_Handler")));
// Device interrupts by position; the STM32F4 board overrides the ones it uses (CAN1, TIM).
void IRQ_Handler() __attribute__((weak, alias("Default_Handler")));
}

namespace {
constexpr int kDeviceIrqs = 98;  // enough for STM32F405/F407 (82) and mps2-an386
using Vector = void (*)();
struct VectorTable {
  uint32_t* initial_sp;
  Vector core[15];
  Vector device[kDeviceIrqs];
};
}  // namespace

extern "C" Vector g_device_irq_handlers[kDeviceIrqs];
__attribute__((weak)) Vector g_device_irq_handlers[kDeviceIrqs] = {};

extern "C" void IRQ_Dispatch() {
  // IPSR holds the active exception number; device IRQ n is exception 16 + n.
  uint32_t ipsr;
  __asm volatile("mrs %0, ipsr" : "=r"(ipsr));
  const uint32_t n = (ipsr & 0x1FFu) - 16u;
  if (n < static_cast<uint32_t>(kDeviceIrqs) && g_device_irq_handlers[n] != nullptr) {
    g_device_irq_handlers[n]();
    return;
  }
  Default_Handler();
}

#define FILL10 IRQ_Dispatch, IRQ_Dispatch, IRQ_Dispatch, IRQ_Dispatch, IRQ_Dispatch, \
               IRQ_Dispatch, IRQ_Dispatch, IRQ_Dispatch, IRQ_Dispatch, IRQ_Dispatch

__attribute__((section(".isr_vector"), used)) const VectorTable g_vector_table = {
    &_estack,
    {Reset_Handler, NMI_Handler, HardFault_Handler, MemManage_Handler, BusFault_Handler,
     UsageFault_Handler, nullptr, nullptr, nullptr, nullptr, SVC_Handler, DebugMon_Handler,
     nullptr, PendSV_Handler, SysTick_Handler},
    {FILL10, FILL10, FILL10, FILL10, FILL10, FILL10, FILL10, FILL10, FILL10, IRQ_Dispatch,
     IRQ_Dispatch, IRQ_Dispatch, IRQ_Dispatch, IRQ_Dispatch, IRQ_Dispatch, IRQ_Dispatch,
     IRQ_Dispatch}};
static_assert(sizeof(VectorTable) == (16 + kDeviceIrqs) * sizeof(void*), "vector table size");

extern "C" void Reset_Handler() {
  // FPU first: CP10/CP11 full access (CPACR), before any code that may touch s-registers.
  volatile uint32_t* const cpacr = reinterpret_cast<volatile uint32_t*>(0xE000ED88u);
  *cpacr |= 0xFu << 20;
  __asm volatile("dsb\n isb");

  for (uint32_t *src = &_sidata, *dst = &_sdata; dst < &_edata;) *dst++ = *src++;
  for (uint32_t* dst = &_sbss; dst < &_ebss;) *dst++ = 0;
  for (Vector* f = __init_array_start; f < __init_array_end; ++f) (*f)();

  main();
  for (;;) {
  }
}

extern "C" void Default_Handler() {
  // An unexpected exception: stop here where a debugger sees it; the watchdog (if started)
  // resets the chip, and every output stays in its reset (safe) state.
  for (;;) {
  }
}
