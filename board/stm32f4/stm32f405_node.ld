/* STM32F405/F407 node images (erm_master_stm32f4, joint_drive_stm32f4): as stm32f405.ld, with
   the stack reservation given per image on the link line (-Wl,--defsym=NODE_STACK_SIZE=...),
   sized from the image's worst-case stack figure with margin. */
MEMORY
{
  FLASH (rx)  : ORIGIN = 0x08000000, LENGTH = 1024K
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 128K
  CCM   (rw)  : ORIGIN = 0x10000000, LENGTH = 64K
}
STACK_SIZE = DEFINED(NODE_STACK_SIZE) ? NODE_STACK_SIZE : 4K;
INCLUDE common.ld
