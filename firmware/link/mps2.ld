/* MPS2 AN385/AN386/AN500 in QEMU: 4 MB of SSRAM for code at 0, 4 MB for data at 0x20000000. */
MEMORY
{
    FLASH (rx) : ORIGIN = 0x00000000, LENGTH = 4M
    RAM (rwx) : ORIGIN = 0x20000000, LENGTH = 4M
}
MIN_STACK = 8K;
INCLUDE sections.ld
