#pragma once
// STM32F405/F407 register map: only what the drivers in board/stm32f4/ use.  Names follow
// the reference manual RM0090 (Rev 19) as PERIPH_REG and PERIPH_REG_FIELD; offsets are byte
// offsets from the peripheral's base address.  Cortex-M4 core registers (DWT, CoreDebug,
// SysTick, NVIC) follow the ARMv7-M ARM (DDI 0403) and PM0214.
//
// Every driver takes its peripheral's base as a `volatile uint32_t*` (default: the real
// address below), so a host test can point it at a zero-initialised array instead.
#include <cstdint>

namespace rm0090 {

// Register word at a byte offset from a peripheral base.
inline volatile uint32_t& Reg(volatile uint32_t* base, uint32_t byte_offset) {
  return base[byte_offset / 4u];
}
inline volatile uint32_t* Periph(uintptr_t address) {
  return reinterpret_cast<volatile uint32_t*>(address);
}

// ---- Memory map (RM0090 2.3, Table 1) ----
constexpr uintptr_t TIM2_BASE = 0x40000000u;
constexpr uintptr_t TIM3_BASE = 0x40000400u;
constexpr uintptr_t TIM4_BASE = 0x40000800u;
constexpr uintptr_t TIM5_BASE = 0x40000C00u;
constexpr uintptr_t IWDG_BASE = 0x40003000u;
constexpr uintptr_t CAN1_BASE = 0x40006400u;
constexpr uintptr_t CAN2_BASE = 0x40006800u;
constexpr uintptr_t PWR_BASE = 0x40007000u;
constexpr uintptr_t TIM1_BASE = 0x40010000u;
constexpr uintptr_t TIM8_BASE = 0x40010400u;
constexpr uintptr_t GPIOA_BASE = 0x40020000u;  // GPIOx = GPIOA_BASE + 0x400 * x (A=0 .. I=8)
constexpr uintptr_t GPIO_PORT_STRIDE = 0x400u;
constexpr uintptr_t RCC_BASE = 0x40023800u;
constexpr uintptr_t FLASH_R_BASE = 0x40023C00u;
constexpr uintptr_t DWT_BASE = 0xE0001000u;
constexpr uintptr_t SYSTICK_BASE = 0xE000E010u;
constexpr uintptr_t NVIC_BASE = 0xE000E100u;
constexpr uintptr_t COREDEBUG_BASE = 0xE000EDF0u;
constexpr uintptr_t DBGMCU_BASE = 0xE0042000u;

// Register block sizes in words (for fake blocks in tests).
constexpr uint32_t RCC_WORDS = 0x90u / 4u;
constexpr uint32_t FLASH_WORDS = 0x18u / 4u;
constexpr uint32_t PWR_WORDS = 0x08u / 4u;
constexpr uint32_t GPIO_WORDS = 0x28u / 4u;
constexpr uint32_t TIM_WORDS = 0x54u / 4u;
constexpr uint32_t CAN_WORDS = 0x320u / 4u;
constexpr uint32_t IWDG_WORDS = 0x10u / 4u;
constexpr uint32_t DWT_WORDS = 0xFB4u / 4u;
constexpr uint32_t COREDEBUG_WORDS = 0x10u / 4u;
constexpr uint32_t NVIC_WORDS = 0x20u / 4u;

// ---- RCC (RM0090 7.3) ----
constexpr uint32_t RCC_CR = 0x00u;
constexpr uint32_t RCC_CR_HSION = 1u << 0;
constexpr uint32_t RCC_CR_HSIRDY = 1u << 1;
constexpr uint32_t RCC_CR_HSEON = 1u << 16;
constexpr uint32_t RCC_CR_HSERDY = 1u << 17;
constexpr uint32_t RCC_CR_HSEBYP = 1u << 18;
constexpr uint32_t RCC_CR_CSSON = 1u << 19;
constexpr uint32_t RCC_CR_PLLON = 1u << 24;
constexpr uint32_t RCC_CR_PLLRDY = 1u << 25;

constexpr uint32_t RCC_PLLCFGR = 0x04u;
constexpr uint32_t RCC_PLLCFGR_PLLM_Pos = 0;   // 6 bits, 2..63
constexpr uint32_t RCC_PLLCFGR_PLLN_Pos = 6;   // 9 bits, 50..432
constexpr uint32_t RCC_PLLCFGR_PLLP_Pos = 16;  // 2 bits: 00=/2 01=/4 10=/6 11=/8
constexpr uint32_t RCC_PLLCFGR_PLLSRC_HSE = 1u << 22;
constexpr uint32_t RCC_PLLCFGR_PLLQ_Pos = 24;  // 4 bits, 2..15
// Fields this driver owns; the other bits (bit 29 reads 1 after reset) are kept.
constexpr uint32_t RCC_PLLCFGR_FIELDS = 0x3Fu | (0x1FFu << 6) | (0x3u << 16) | (1u << 22) | (0xFu << 24);

constexpr uint32_t RCC_CFGR = 0x08u;
constexpr uint32_t RCC_CFGR_SW_Msk = 0x3u << 0;
constexpr uint32_t RCC_CFGR_SW_HSI = 0x0u << 0;
constexpr uint32_t RCC_CFGR_SW_HSE = 0x1u << 0;
constexpr uint32_t RCC_CFGR_SW_PLL = 0x2u << 0;
constexpr uint32_t RCC_CFGR_SWS_Msk = 0x3u << 2;
constexpr uint32_t RCC_CFGR_SWS_HSI = 0x0u << 2;
constexpr uint32_t RCC_CFGR_SWS_PLL = 0x2u << 2;
constexpr uint32_t RCC_CFGR_HPRE_Pos = 4;   // 0xxx: /1; 1000: /2 ... 1111: /512
constexpr uint32_t RCC_CFGR_HPRE_Msk = 0xFu << 4;
constexpr uint32_t RCC_CFGR_PPRE1_Pos = 10;  // 0xx: /1; 100: /2; 101: /4; 110: /8; 111: /16
constexpr uint32_t RCC_CFGR_PPRE1_Msk = 0x7u << 10;
constexpr uint32_t RCC_CFGR_PPRE2_Pos = 13;
constexpr uint32_t RCC_CFGR_PPRE2_Msk = 0x7u << 13;

constexpr uint32_t RCC_AHB1ENR = 0x30u;
constexpr uint32_t RCC_AHB1ENR_GPIOAEN = 1u << 0;  // GPIOxEN = 1 << x
constexpr uint32_t RCC_APB1ENR = 0x40u;
constexpr uint32_t RCC_APB1ENR_TIM2EN = 1u << 0;
constexpr uint32_t RCC_APB1ENR_TIM3EN = 1u << 1;
constexpr uint32_t RCC_APB1ENR_TIM4EN = 1u << 2;
constexpr uint32_t RCC_APB1ENR_TIM5EN = 1u << 3;
constexpr uint32_t RCC_APB1ENR_CAN1EN = 1u << 25;
constexpr uint32_t RCC_APB1ENR_CAN2EN = 1u << 26;
constexpr uint32_t RCC_APB1ENR_PWREN = 1u << 28;
constexpr uint32_t RCC_APB2ENR = 0x44u;
constexpr uint32_t RCC_APB2ENR_TIM1EN = 1u << 0;
constexpr uint32_t RCC_APB2ENR_TIM8EN = 1u << 1;
constexpr uint32_t RCC_CSR = 0x74u;
constexpr uint32_t RCC_CSR_LSION = 1u << 0;
constexpr uint32_t RCC_CSR_LSIRDY = 1u << 1;
constexpr uint32_t RCC_CSR_RMVF = 1u << 24;      // write 1: clear the reset flags
constexpr uint32_t RCC_CSR_BORRSTF = 1u << 25;
constexpr uint32_t RCC_CSR_PINRSTF = 1u << 26;
constexpr uint32_t RCC_CSR_PORRSTF = 1u << 27;
constexpr uint32_t RCC_CSR_SFTRSTF = 1u << 28;
constexpr uint32_t RCC_CSR_IWDGRSTF = 1u << 29;
constexpr uint32_t RCC_CSR_WWDGRSTF = 1u << 30;
constexpr uint32_t RCC_CSR_LPWRRSTF = 1u << 31;

// ---- FLASH interface (RM0090 3.9) ----
constexpr uint32_t FLASH_ACR = 0x00u;
constexpr uint32_t FLASH_ACR_LATENCY_Msk = 0x7u << 0;
constexpr uint32_t FLASH_ACR_PRFTEN = 1u << 8;
constexpr uint32_t FLASH_ACR_ICEN = 1u << 9;
constexpr uint32_t FLASH_ACR_DCEN = 1u << 10;
constexpr uint32_t FLASH_ACR_ICRST = 1u << 11;
constexpr uint32_t FLASH_ACR_DCRST = 1u << 12;

// ---- PWR (RM0090 5.4) ----
constexpr uint32_t PWR_CR = 0x00u;
constexpr uint32_t PWR_CR_VOS = 1u << 14;  // F405/F407: 1 = scale 1 (needed for 168 MHz)

// ---- GPIO (RM0090 8.4) ----
constexpr uint32_t GPIO_MODER = 0x00u;  // 2 bits per pin
constexpr uint32_t GPIO_MODER_INPUT = 0x0u;
constexpr uint32_t GPIO_MODER_OUTPUT = 0x1u;
constexpr uint32_t GPIO_MODER_AF = 0x2u;
constexpr uint32_t GPIO_MODER_ANALOG = 0x3u;
constexpr uint32_t GPIO_OTYPER = 0x04u;  // 1 bit per pin: 1 = open drain
constexpr uint32_t GPIO_OSPEEDR = 0x08u;  // 2 bits per pin: 0 low .. 3 very high
constexpr uint32_t GPIO_PUPDR = 0x0Cu;  // 2 bits per pin
constexpr uint32_t GPIO_PUPDR_NONE = 0x0u;
constexpr uint32_t GPIO_PUPDR_UP = 0x1u;
constexpr uint32_t GPIO_PUPDR_DOWN = 0x2u;
constexpr uint32_t GPIO_IDR = 0x10u;
constexpr uint32_t GPIO_ODR = 0x14u;
constexpr uint32_t GPIO_BSRR = 0x18u;  // bits 0-15 set, 16-31 reset (atomic)
constexpr uint32_t GPIO_AFRL = 0x20u;  // 4 bits per pin, pins 0-7
constexpr uint32_t GPIO_AFRH = 0x24u;  // pins 8-15

// ---- TIM1/TIM8 advanced-control timers (RM0090 17.4) and TIM2-5 (18.4) ----
constexpr uint32_t TIM_CR1 = 0x00u;
constexpr uint32_t TIM_CR1_CEN = 1u << 0;
constexpr uint32_t TIM_CR1_DIR = 1u << 4;
constexpr uint32_t TIM_CR1_CMS_Pos = 5;  // 00 edge, 01 centre-aligned mode 1, 10 mode 2, 11 mode 3
constexpr uint32_t TIM_CR1_CMS_CENTER1 = 0x1u << 5;
constexpr uint32_t TIM_CR1_ARPE = 1u << 7;
constexpr uint32_t TIM_CR2 = 0x04u;
constexpr uint32_t TIM_CR2_OIS1 = 1u << 8;
constexpr uint32_t TIM_CR2_OIS1N = 1u << 9;
constexpr uint32_t TIM_CR2_OIS2 = 1u << 10;
constexpr uint32_t TIM_CR2_OIS2N = 1u << 11;
constexpr uint32_t TIM_SMCR = 0x08u;
constexpr uint32_t TIM_SMCR_SMS_Msk = 0x7u << 0;
constexpr uint32_t TIM_SMCR_SMS_ENCODER3 = 0x3u << 0;  // count on TI1 and TI2 edges
constexpr uint32_t TIM_DIER = 0x0Cu;
constexpr uint32_t TIM_DIER_BIE = 1u << 7;
constexpr uint32_t TIM_SR = 0x10u;
constexpr uint32_t TIM_SR_UIF = 1u << 0;
constexpr uint32_t TIM_SR_BIF = 1u << 7;
constexpr uint32_t TIM_EGR = 0x14u;
constexpr uint32_t TIM_EGR_UG = 1u << 0;
constexpr uint32_t TIM_CCMR1 = 0x18u;
constexpr uint32_t TIM_CCMR1_CC1S_Pos = 0;  // output: 00; input on TI1: 01
constexpr uint32_t TIM_CCMR1_OC1PE = 1u << 3;
constexpr uint32_t TIM_CCMR1_OC1M_Pos = 4;
constexpr uint32_t TIM_CCMR1_IC1F_Pos = 4;
constexpr uint32_t TIM_CCMR1_CC2S_Pos = 8;
constexpr uint32_t TIM_CCMR1_OC2PE = 1u << 11;
constexpr uint32_t TIM_CCMR1_OC2M_Pos = 12;
constexpr uint32_t TIM_CCMR1_IC2F_Pos = 12;
constexpr uint32_t TIM_OCM_PWM1 = 0x6u;  // OCxM = 110: active while CNT < CCRx
constexpr uint32_t TIM_CCMR2 = 0x1Cu;
constexpr uint32_t TIM_CCER = 0x20u;
constexpr uint32_t TIM_CCER_CC1E = 1u << 0;
constexpr uint32_t TIM_CCER_CC1P = 1u << 1;
constexpr uint32_t TIM_CCER_CC1NE = 1u << 2;
constexpr uint32_t TIM_CCER_CC1NP = 1u << 3;
constexpr uint32_t TIM_CCER_CC2E = 1u << 4;
constexpr uint32_t TIM_CCER_CC2P = 1u << 5;
constexpr uint32_t TIM_CCER_CC2NE = 1u << 6;
constexpr uint32_t TIM_CCER_CC2NP = 1u << 7;
constexpr uint32_t TIM_CNT = 0x24u;
constexpr uint32_t TIM_PSC = 0x28u;
constexpr uint32_t TIM_ARR = 0x2Cu;
constexpr uint32_t TIM_RCR = 0x30u;
constexpr uint32_t TIM_CCR1 = 0x34u;
constexpr uint32_t TIM_CCR2 = 0x38u;
constexpr uint32_t TIM_CCR3 = 0x3Cu;
constexpr uint32_t TIM_CCR4 = 0x40u;
constexpr uint32_t TIM_BDTR = 0x44u;
constexpr uint32_t TIM_BDTR_DTG_Msk = 0xFFu << 0;
constexpr uint32_t TIM_BDTR_LOCK_Pos = 8;
constexpr uint32_t TIM_BDTR_OSSI = 1u << 10;
constexpr uint32_t TIM_BDTR_OSSR = 1u << 11;
constexpr uint32_t TIM_BDTR_BKE = 1u << 12;
constexpr uint32_t TIM_BDTR_BKP = 1u << 13;
constexpr uint32_t TIM_BDTR_AOE = 1u << 14;
constexpr uint32_t TIM_BDTR_MOE = 1u << 15;

// ---- bxCAN (RM0090 32.9) ----
constexpr uint32_t CAN_MCR = 0x000u;
constexpr uint32_t CAN_MCR_INRQ = 1u << 0;
constexpr uint32_t CAN_MCR_SLEEP = 1u << 1;
constexpr uint32_t CAN_MCR_TXFP = 1u << 2;
constexpr uint32_t CAN_MCR_RFLM = 1u << 3;
constexpr uint32_t CAN_MCR_NART = 1u << 4;
constexpr uint32_t CAN_MCR_AWUM = 1u << 5;
constexpr uint32_t CAN_MCR_ABOM = 1u << 6;
constexpr uint32_t CAN_MCR_TTCM = 1u << 7;
constexpr uint32_t CAN_MCR_RESET = 1u << 15;
constexpr uint32_t CAN_MCR_DBF = 1u << 16;  // reset 1: CAN frozen while a debugger halts the core
constexpr uint32_t CAN_MSR = 0x004u;
constexpr uint32_t CAN_MSR_INAK = 1u << 0;
constexpr uint32_t CAN_MSR_SLAK = 1u << 1;
constexpr uint32_t CAN_MSR_ERRI = 1u << 2;
constexpr uint32_t CAN_TSR = 0x008u;
constexpr uint32_t CAN_TSR_TME0 = 1u << 26;  // TMEi = TME0 << i
constexpr uint32_t CAN_RF0R = 0x00Cu;
constexpr uint32_t CAN_RF0R_FMP0_Msk = 0x3u << 0;
constexpr uint32_t CAN_RF0R_FULL0 = 1u << 3;
constexpr uint32_t CAN_RF0R_FOVR0 = 1u << 4;
constexpr uint32_t CAN_RF0R_RFOM0 = 1u << 5;
constexpr uint32_t CAN_IER = 0x014u;
constexpr uint32_t CAN_IER_FMPIE0 = 1u << 1;
constexpr uint32_t CAN_IER_FOVIE0 = 1u << 3;
constexpr uint32_t CAN_ESR = 0x018u;
constexpr uint32_t CAN_ESR_EWGF = 1u << 0;
constexpr uint32_t CAN_ESR_EPVF = 1u << 1;
constexpr uint32_t CAN_ESR_BOFF = 1u << 2;
constexpr uint32_t CAN_ESR_LEC_Pos = 4;
constexpr uint32_t CAN_ESR_LEC_Msk = 0x7u << 4;
constexpr uint32_t CAN_ESR_TEC_Pos = 16;
constexpr uint32_t CAN_ESR_REC_Pos = 24;
constexpr uint32_t CAN_BTR = 0x01Cu;
constexpr uint32_t CAN_BTR_BRP_Pos = 0;   // prescaler - 1, 10 bits
constexpr uint32_t CAN_BTR_TS1_Pos = 16;  // BS1 - 1, 4 bits
constexpr uint32_t CAN_BTR_TS2_Pos = 20;  // BS2 - 1, 3 bits
constexpr uint32_t CAN_BTR_SJW_Pos = 24;  // SJW - 1, 2 bits
constexpr uint32_t CAN_BTR_LBKM = 1u << 30;
constexpr uint32_t CAN_BTR_SILM = 1u << 31;
// TX mailbox i: CAN_TIxR = CAN_TI0R + 0x10 * i, likewise TDTxR, TDLxR, TDHxR.
constexpr uint32_t CAN_TI0R = 0x180u;
constexpr uint32_t CAN_TDT0R = 0x184u;
constexpr uint32_t CAN_TDL0R = 0x188u;
constexpr uint32_t CAN_TDH0R = 0x18Cu;
constexpr uint32_t CAN_TX_MAILBOX_STRIDE = 0x10u;
constexpr uint32_t CAN_TIxR_TXRQ = 1u << 0;
constexpr uint32_t CAN_TIxR_RTR = 1u << 1;
constexpr uint32_t CAN_TIxR_IDE = 1u << 2;
constexpr uint32_t CAN_TIxR_STID_Pos = 21;
constexpr uint32_t CAN_RI0R = 0x1B0u;
constexpr uint32_t CAN_RDT0R = 0x1B4u;
constexpr uint32_t CAN_RDL0R = 0x1B8u;
constexpr uint32_t CAN_RDH0R = 0x1BCu;
// Filter registers live in CAN1's block only (shared by CAN1 and CAN2).
constexpr uint32_t CAN_FMR = 0x200u;
constexpr uint32_t CAN_FMR_FINIT = 1u << 0;
constexpr uint32_t CAN_FMR_CAN2SB_Pos = 8;
constexpr uint32_t CAN_FMR_CAN2SB_Msk = 0x3Fu << 8;
constexpr uint32_t CAN_FM1R = 0x204u;   // 0 = mask mode, 1 = list mode
constexpr uint32_t CAN_FS1R = 0x20Cu;   // 0 = two 16-bit filters, 1 = one 32-bit filter
constexpr uint32_t CAN_FFA1R = 0x214u;  // 0 = FIFO0, 1 = FIFO1
constexpr uint32_t CAN_FA1R = 0x21Cu;   // 1 = bank active
constexpr uint32_t CAN_F0R1 = 0x240u;   // FiRx = CAN_F0R1 + 8 * i + 4 * (x - 1)
constexpr uint32_t CAN_FILTER_BANKS = 28;

// ---- IWDG (RM0090 21.4) ----
constexpr uint32_t IWDG_KR = 0x00u;
constexpr uint32_t IWDG_KR_UNLOCK = 0x5555u;
constexpr uint32_t IWDG_KR_RELOAD = 0xAAAAu;
constexpr uint32_t IWDG_KR_START = 0xCCCCu;
constexpr uint32_t IWDG_PR = 0x04u;   // 0: /4 .. 6: /256
constexpr uint32_t IWDG_RLR = 0x08u;  // 12 bits
constexpr uint32_t IWDG_SR = 0x0Cu;
constexpr uint32_t IWDG_SR_PVU = 1u << 0;
constexpr uint32_t IWDG_SR_RVU = 1u << 1;

// ---- Cortex-M4 core: DWT (DDI 0403 C1.8), CoreDebug DEMCR (C1.6.5), SysTick, NVIC ----
constexpr uint32_t DWT_CTRL = 0x000u;
constexpr uint32_t DWT_CTRL_CYCCNTENA = 1u << 0;
constexpr uint32_t DWT_CYCCNT = 0x004u;
constexpr uint32_t DWT_LAR = 0xFB0u;
constexpr uint32_t DWT_LAR_UNLOCK = 0xC5ACCE55u;
constexpr uint32_t COREDEBUG_DEMCR = 0x00Cu;
constexpr uint32_t COREDEBUG_DEMCR_TRCENA = 1u << 24;
constexpr uint32_t SYST_CSR = 0x0u;
constexpr uint32_t SYST_RVR = 0x4u;
constexpr uint32_t SYST_CVR = 0x8u;
constexpr uint32_t NVIC_ISER0 = 0x000u;  // ISERn = ISER0 + 4 n, bit (irq mod 32)

// ---- DBGMCU (RM0090 38.16) ----
constexpr uint32_t DBGMCU_APB1_FZ = 0x08u;
constexpr uint32_t DBGMCU_APB1_FZ_DBG_IWDG_STOP = 1u << 12;

// STM32F405/F407 interrupt numbers (RM0090 Table 61).
constexpr uint32_t CAN1_RX0_IRQn = 20;
constexpr uint32_t TIM1_BRK_TIM9_IRQn = 24;

}  // namespace rm0090
