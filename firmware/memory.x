/* STM32H743xI-class Cortex-M7 (480 MHz): 2 MiB flash; the 512 KiB AXI SRAM (D1 domain) holds
   .data, .bss (the whole firmware state) and the stack. Adjust per board: the 128 KiB DTCM at
   0x20000000 is faster (zero wait states) and can take the analyser once linked there. */
MEMORY
{
  FLASH : ORIGIN = 0x08000000, LENGTH = 2048K
  RAM   : ORIGIN = 0x24000000, LENGTH = 512K
}
