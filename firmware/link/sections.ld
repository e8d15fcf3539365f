/* sections.ld - the layout every board shares: vectors and code in flash, .data copied to RAM,
 * .bss after it, and all the RAM that is left for the stack (painted at reset). */
ENTRY(Reset_Handler)
SECTIONS
{
    .text : {
        KEEP(*(.vectors))
        *(.text*)
        *(.rodata*)
        . = ALIGN(4);
    } > FLASH
    .ARM.exidx : { *(.ARM.exidx*) } > FLASH
    _sidata = LOADADDR(.data);
    .data : {
        _sdata = .;
        *(.data*)
        . = ALIGN(4);
        _edata = .;
    } > RAM AT > FLASH
    .bss (NOLOAD) : {
        _sbss = .;
        *(.bss*)
        *(COMMON)
        . = ALIGN(8);
        _ebss = .;
    } > RAM
    _sstack = _ebss;
    _estack = ORIGIN(RAM) + LENGTH(RAM);
    ASSERT(_estack - _sstack >= MIN_STACK, "not enough RAM left for the stack")
}
