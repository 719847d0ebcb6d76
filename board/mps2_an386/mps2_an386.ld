/* QEMU mps2-an386 (Cortex-M4F): 4 MB SSRAM1 at 0x0 holds code and the vector table,
   4 MB SSRAM2/3 at 0x20000000 holds data. */
MEMORY
{
  FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 4M
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 4M
}
STACK_SIZE = 32K;
INCLUDE common.ld
