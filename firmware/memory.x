/* A generic Cortex-M7-class part: 2 MiB flash, 512 KiB RAM (e.g. STM32H7-like). Adjust per board. */
MEMORY
{
  FLASH : ORIGIN = 0x08000000, LENGTH = 2048K
  RAM   : ORIGIN = 0x20000000, LENGTH = 512K
}
