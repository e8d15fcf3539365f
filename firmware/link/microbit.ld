/* micro:bit v1, nRF51822: 256 KB flash, 16 KB RAM. */
MEMORY
{
    FLASH (rx) : ORIGIN = 0x00000000, LENGTH = 256K
    RAM (rwx) : ORIGIN = 0x20000000, LENGTH = 16K
}
MIN_STACK = 3K;
INCLUDE sections.ld
