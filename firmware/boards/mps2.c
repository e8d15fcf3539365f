/* mps2.c - ARM MPS2 boards (AN385 Cortex-M3, AN386 Cortex-M4, AN500 Cortex-M7) as QEMU models
 * them: CMSDK APB UART0 for the link, SysTick for ticks. */
#include "../board.h"

#define UART0 0x40004000u
#define UART_DATA (*(volatile uint32_t *)(UART0 + 0x00))
#define UART_STATE (*(volatile uint32_t *)(UART0 + 0x04)) /* bit 0 TX full, bit 1 RX full */
#define UART_CTRL (*(volatile uint32_t *)(UART0 + 0x08))  /* bit 0 TX enable, bit 1 RX enable */
#define UART_BAUDDIV (*(volatile uint32_t *)(UART0 + 0x10))

#define SYST_CSR (*(volatile uint32_t *)0xE000E010u)
#define SYST_RVR (*(volatile uint32_t *)0xE000E014u)
#define SYST_CVR (*(volatile uint32_t *)0xE000E018u)

#define CPU_HZ 25000000u
#define BAUD 921600u

static volatile uint32_t systick_wraps;

void SysTick_Handler(void);
void SysTick_Handler(void)
{
    systick_wraps++;
}

static uint32_t ticks(void)
{
    uint32_t hi, lo;
    do { /* re-read if the counter wrapped in between */
        hi = systick_wraps;
        lo = SYST_CVR;
    } while (hi != systick_wraps);
    return (hi << 24) + (0xFFFFFFu - lo);
}

static void init(void)
{
    UART_BAUDDIV = CPU_HZ / BAUD;
    UART_CTRL = 3u;
    SYST_RVR = 0xFFFFFFu;
    SYST_CVR = 0;
    SYST_CSR = 7u; /* processor clock, interrupt on wrap, enabled */
}

static void uart_write(const uint8_t *p, size_t n)
{
    for (size_t i = 0; i < n; i++) {
        while (UART_STATE & 1u) {
        }
        UART_DATA = p[i];
    }
}

static long uart_read(uint8_t *p, size_t cap, uint32_t timeout_ms)
{
    const uint32_t start = ticks(), wait = timeout_ms * (CPU_HZ / 1000u);
    size_t n = 0;
    while (n < cap) {
        if (UART_STATE & 2u) {
            p[n++] = (uint8_t)UART_DATA;
            continue;
        }
        if (n > 0 || ticks() - start >= wait)
            break;
    }
    return (long)n;
}

const board_port board = {BOARD_NAME, CPU_HZ, init, uart_write, uart_read, ticks};
