/* startup.c - reset to main on any Cortex-M: the vector table, .data copied from flash, .bss
 * cleared, the stack painted (so main can report its high-water mark), and the exit through
 * semihosting. */
#include <stdint.h>

#include "board.h"

extern uint32_t _sidata, _sdata, _edata, _sbss, _ebss, _estack, _sstack;
int main(void);
void Reset_Handler(void) __attribute__((noreturn));
void Fault_Handler(void);
void SysTick_Handler(void) __attribute__((weak, alias("Default_Handler")));
void Default_Handler(void);

#define STACK_PAINT 0xA5A5A5A5u

void Reset_Handler(void)
{
    /* the linker's symbols bound different objects as far as C knows: compare addresses */
    const uint32_t *src = &_sidata;
    for (uintptr_t a = (uintptr_t)&_sdata; a < (uintptr_t)&_edata; a += 4)
        *(uint32_t *)a = *src++;
    for (uintptr_t a = (uintptr_t)&_sbss; a < (uintptr_t)&_ebss; a += 4)
        *(uint32_t *)a = 0;
    /* paint the stack below this frame (less a margin), to measure its high-water mark later */
    uintptr_t sp;
    __asm__ volatile("mov %0, sp" : "=r"(sp));
    for (uintptr_t a = (uintptr_t)&_sstack; a < sp - 64u; a += 4)
        *(volatile uint32_t *)a = STACK_PAINT;
    board.init();
    board_exit(main());
}

/* Bytes of stack ever used: the painted words that are no longer paint. */
uint32_t stack_high_water(void);
uint32_t stack_high_water(void)
{
    uintptr_t a = (uintptr_t)&_sstack;
    while (a < (uintptr_t)&_estack && *(const uint32_t *)a == STACK_PAINT)
        a += 4;
    return (uint32_t)((uintptr_t)&_estack - a);
}

void Default_Handler(void)
{
    for (;;) {
    }
}

void Fault_Handler(void)
{
    board_exit(3); /* a fault: say so instead of hanging */
}

void board_exit(int code)
{
    /* SYS_EXIT with ADP_Stopped_ApplicationExit, or SYS_EXIT_EXTENDED with the code */
    static uint32_t block[2];
    block[0] = 0x20026u;
    block[1] = (uint32_t)code;
    register uint32_t r0 __asm__("r0") = code == 0 ? 0x18u : 0x20u;
    register uint32_t r1 __asm__("r1") = code == 0 ? 0x20026u : (uint32_t)block;
    __asm__ volatile("bkpt 0xab" : : "r"(r0), "r"(r1) : "memory");
    for (;;) {
    }
}

__attribute__((section(".vectors"), used)) static void (*const vectors[16])(void) = {
    (void (*)(void))&_estack, Reset_Handler, Fault_Handler, Fault_Handler, Fault_Handler, Fault_Handler,
    Fault_Handler, 0, 0, 0, 0, Default_Handler, Default_Handler, 0, Default_Handler, SysTick_Handler,
};
