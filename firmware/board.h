/* board.h - what the firmware needs from a board: a UART, a tick counter, and a way to stop.
 * A new board is one file in boards/ that defines `board` (and a linker script in link/). */
#ifndef SCANSHADE_FIRMWARE_BOARD_H
#define SCANSHADE_FIRMWARE_BOARD_H

#include <stddef.h>
#include <stdint.h>

typedef struct board_port {
    const char *name;
    uint32_t tick_hz;                          /* ticks per second of ticks() */
    void (*init)(void);                        /* clocks, UART (8N1), tick counter */
    void (*uart_write)(const uint8_t *p, size_t n);
    /* Reads what has arrived, waiting at most timeout_ms for the first byte. */
    long (*uart_read)(uint8_t *p, size_t cap, uint32_t timeout_ms);
    uint32_t (*ticks)(void);
} board_port;

extern const board_port board;

/* Ends the run: under QEMU -semihosting the exit status becomes QEMU's. */
void board_exit(int code) __attribute__((noreturn));

#endif
