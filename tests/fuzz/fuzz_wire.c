/* fuzz_wire.c - libFuzzer: the wire receiver (one-way or reliable, by the first byte) fed
 * packets made from the input: each piece is a packet's bytes (type, seq, payload) given its
 * CRC-16 and COBS framing, or given a damaged CRC, or fed raw as a line's noise, and each
 * framed packet arrives in two parts split anywhere. Checked: every event the receiver
 * delivers agrees with the frame it announced (a ROW inside it, its pixels readable, a
 * FRAME_END's missing rows at most the frame's, a LOG's text terminated), and nothing is
 * read or written outside the receiver's memory (ASan). */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "scanshade/wire.h"

typedef struct st {
    uint16_t w, h;
    int in_frame;
} st;
static void on_event(void *u, const shade_wire_event *ev)
{
    st *s = u;
    if (ev->type == SHADE_WIRE_FRAME_BEGIN) {
        if (ev->width == 0 || ev->height == 0 || ev->width > 64 || ev->height > 32)
            abort();
        s->w = ev->width, s->h = ev->height, s->in_frame = 1;
    } else if (ev->type == SHADE_WIRE_ROW) {
        if (!s->in_frame || ev->y >= s->h || !ev->pixels || ev->count == 0)
            abort();
        if ((uint32_t)ev->x + ev->count > shade_wire_row_units(ev->format, s->w))
            abort();
        volatile uint8_t sum = 0; /* every pixel byte readable */
        for (uint32_t i = 0; i < (uint32_t)ev->count * shade_wire_unit_bytes(ev->format); i++)
            sum ^= ev->pixels[i];
        (void)sum;
    } else if (ev->type == SHADE_WIRE_FRAME_END) {
        if (ev->rows_missing > s->h)
            abort();
        s->in_frame = 0;
    } else if (ev->type == SHADE_WIRE_LOG) {
        if (!ev->text || strlen(ev->text) > 4096)
            abort();
    }
}
static int reply(void *u, const uint8_t *b, size_t n)
{
    (void)u, (void)b, (void)n;
    return 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size < 2)
        return 0;
    const uint8_t cfg = data[0];
    shade_wire_rx_config c;
    memset(&c, 0, sizeof c);
    c.max_packet = (uint16_t)(64 + (cfg & 3) * 100);
    c.max_width = 64, c.max_height = 32;
    c.formats = (uint8_t)((cfg >> 2) & 1 ? 0 : 0x1F);
    c.encodings = 0;
    c.reliable = cfg >> 3 & 1;
    st s = {0, 0, 0};
    c.on_event = on_event, c.user = &s, c.reply = reply;
    const size_t mem_bytes = shade_wire_rx_size(c.max_packet, c.max_width, c.max_height);
    void *mem = malloc(mem_bytes);
    shade_wire_rx rx;
    if (shade_wire_rx_init(&rx, &c, mem, mem_bytes) != 0)
        abort();
    size_t i = 1;
    uint8_t pkt[1024], enc[SHADE_WIRE_COBS_MAX(1024) + 1];
    while (i < size) {
        const uint8_t op = data[i++];
        size_t n = op & 0x3F;
        if (op & 0x40 && i < size)
            n = n << 8 | data[i++];
        if (n > size - i)
            n = size - i;
        if (n > sizeof pkt - 2)
            n = sizeof pkt - 2;
        if ((op & 0xC0) == 0xC0) { /* raw bytes, as a line's noise */
            shade_wire_rx_feed(&rx, data + i, n);
            i += n;
            continue;
        }
        memcpy(pkt, data + i, n);
        i += n;
        uint16_t crc = shade_crc16(0xFFFF, pkt, n);
        if (op & 0x80)
            crc ^= 1; /* damaged */
        pkt[n] = (uint8_t)(crc >> 8), pkt[n + 1] = (uint8_t)crc;
        const size_t e = shade_cobs_encode(pkt, n + 2, enc);
        enc[e] = 0;
        /* in two pieces split where the packet's length says */
        const size_t cut = n ? (size_t)pkt[0] % (e + 1) : 0;
        shade_wire_rx_feed(&rx, enc, cut);
        shade_wire_rx_feed(&rx, enc + cut, e + 1 - cut);
    }
    uint16_t miss[64];
    if (shade_wire_rx_missing(&rx, miss, 64) > 4096)
        abort();
    free(mem);
    return 0;
}
