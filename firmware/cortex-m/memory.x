/* ARM MPS2 AN386 (Cortex-M4) as qemu models it: 4 MiB ZBT SSRAM1 for code at 0, 4 MiB
   SSRAM2/3 for data at 0x20000000. */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 4M
  RAM   : ORIGIN = 0x20000000, LENGTH = 4M
}
