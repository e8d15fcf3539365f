/* wire_codec.c - the pieces of the wire format: CRCs, COBS framing, the delta row code. */
#include "scanshade/wire.h"

/* CRC-16/CCITT-FALSE, a nibble at a time from a 16-entry table (32 bytes of flash). */
static const uint16_t crc16_nibble[16] = {
    0x0000, 0x1021, 0x2042, 0x3063, 0x4084, 0x50A5, 0x60C6, 0x70E7,
    0x8108, 0x9129, 0xA14A, 0xB16B, 0xC18C, 0xD1AD, 0xE1CE, 0xF1EF,
};

uint16_t shade_crc16(uint16_t crc, const uint8_t *p, size_t n)
{
    for (size_t i = 0; i < n; i++) {
        crc = (uint16_t)((crc << 4) ^ crc16_nibble[(crc >> 12) ^ (p[i] >> 4)]);
        crc = (uint16_t)((crc << 4) ^ crc16_nibble[(crc >> 12) ^ (p[i] & 0x0Fu)]);
    }
    return crc;
}

/* CRC-32 (reflected 0xEDB88320), a nibble at a time. */
static const uint32_t crc32_nibble[16] = {
    0x00000000, 0x1DB71064, 0x3B6E20C8, 0x26D930AC, 0x76DC4190, 0x6B6B51F4, 0x4DB26158, 0x5005713C,
    0xEDB88320, 0xF00F9344, 0xD6D6A3E8, 0xCB61B38C, 0x9B64C2B0, 0x86D3D2D4, 0xA00AE278, 0xBDBDF21C,
};

uint32_t shade_crc32(uint32_t crc, const uint8_t *p, size_t n)
{
    crc = ~crc;
    for (size_t i = 0; i < n; i++) {
        crc = (crc >> 4) ^ crc32_nibble[(crc ^ p[i]) & 0x0Fu];
        crc = (crc >> 4) ^ crc32_nibble[(crc ^ (uint32_t)(p[i] >> 4)) & 0x0Fu];
    }
    return ~crc;
}

size_t shade_cobs_encode(const uint8_t *in, size_t n, uint8_t *out)
{
    size_t code_at = 0, o = 1;
    uint8_t code = 1;
    for (size_t i = 0; i < n; i++) {
        if (in[i] == 0) {
            out[code_at] = code;
            code_at = o++;
            code = 1;
        } else {
            out[o++] = in[i];
            if (++code == 0xFF) {
                out[code_at] = code;
                code_at = o++;
                code = 1;
            }
        }
    }
    out[code_at] = code;
    out[o++] = 0;
    return o;
}

long shade_cobs_decode(const uint8_t *in, size_t n, uint8_t *out)
{
    size_t i = 0, o = 0;
    while (i < n) {
        const uint8_t code = in[i++];
        if (code == 0 || i + code - 1u > n)
            return -1;
        for (uint8_t k = 1; k < code; k++) {
            if (in[i] == 0)
                return -1;
            out[o++] = in[i++];
        }
        if (code != 0xFF && i < n)
            out[o++] = 0;
    }
    return (long)o;
}

int shade_wire_format_code(shade_format f)
{
    return f == SHADE_GRAY8 ? SHADE_WIRE_FMT_GRAY8 : f == SHADE_RGB565 ? SHADE_WIRE_FMT_RGB565
         : f == SHADE_RGB888 ? SHADE_WIRE_FMT_RGB888 : 0;
}

shade_format shade_wire_format_of(int code)
{
    return code == SHADE_WIRE_FMT_GRAY8 ? SHADE_GRAY8 : code == SHADE_WIRE_FMT_RGB565 ? SHADE_RGB565
         : code == SHADE_WIRE_FMT_RGB888 ? SHADE_RGB888 : (shade_format)0;
}

/* ---- delta row code -------------------------------------------------------------------- */

typedef struct chans { int c[3]; } chans; /* r, g, b (gray: c[0] only) */

static chans get_chans(const uint8_t *p, shade_format f)
{
    chans v = {{0, 0, 0}};
    if (f == SHADE_GRAY8) {
        v.c[0] = p[0];
    } else if (f == SHADE_RGB565) {
        const unsigned w = (unsigned)p[0] << 8 | p[1];
        v.c[0] = (int)(w >> 11), v.c[1] = (int)((w >> 5) & 63u), v.c[2] = (int)(w & 31u);
    } else {
        v.c[0] = p[0], v.c[1] = p[1], v.c[2] = p[2];
    }
    return v;
}

/* Stores channels as a pixel; 0 if any channel is outside the format's range. */
static int put_chans(uint8_t *p, shade_format f, chans v)
{
    const int max[3] = {f == SHADE_RGB565 ? 31 : 255, f == SHADE_RGB565 ? 63 : 255, f == SHADE_RGB565 ? 31 : 255};
    const int nc = f == SHADE_GRAY8 ? 1 : 3;
    for (int k = 0; k < nc; k++)
        if (v.c[k] < 0 || v.c[k] > max[k])
            return 0;
    if (f == SHADE_GRAY8) {
        p[0] = (uint8_t)v.c[0];
    } else if (f == SHADE_RGB565) {
        const unsigned w = (unsigned)v.c[0] << 11 | (unsigned)v.c[1] << 5 | (unsigned)v.c[2];
        p[0] = (uint8_t)(w >> 8), p[1] = (uint8_t)w;
    } else {
        p[0] = (uint8_t)v.c[0], p[1] = (uint8_t)v.c[1], p[2] = (uint8_t)v.c[2];
    }
    return 1;
}

static int same(chans a, chans b) { return a.c[0] == b.c[0] && a.c[1] == b.c[1] && a.c[2] == b.c[2]; }

size_t shade_wire_delta_encode(const uint8_t *pixels, uint16_t count, shade_format f, uint8_t *out,
                               size_t cap)
{
    const unsigned bpp = shade_format_bytes(f);
    const size_t raw = (size_t)count * bpp;
    const size_t limit = cap < raw ? cap : raw;
    chans prev = {{0, 0, 0}};
    size_t o = 0, lit_at = 0;
    unsigned lit = 0; /* pixels in the literal op at out[lit_at], 0 when none is open */
    for (uint16_t i = 0; i < count;) {
        const chans cur = get_chans(pixels + (size_t)i * bpp, f);
        if (same(cur, prev)) {
            unsigned run = 1;
            while (i + run < count && run < 64 && same(get_chans(pixels + (size_t)(i + run) * bpp, f), prev))
                run++;
            if (o + 1 > limit)
                return 0;
            out[o++] = (uint8_t)(run - 1);
            i = (uint16_t)(i + run);
            lit = 0;
            continue;
        }
        const int dr = cur.c[0] - prev.c[0], dg = cur.c[1] - prev.c[1], db = cur.c[2] - prev.c[2];
        if (f == SHADE_GRAY8 ? (dr >= -32 && dr <= 31)
                             : (dr >= -2 && dr <= 1 && dg >= -2 && dg <= 1 && db >= -2 && db <= 1)) {
            if (o + 1 > limit)
                return 0;
            out[o++] = f == SHADE_GRAY8 ? (uint8_t)(0x40 | (dr + 32))
                                        : (uint8_t)(0x40 | (dr + 2) << 4 | (dg + 2) << 2 | (db + 2));
            lit = 0;
        } else if (f != SHADE_GRAY8 && dg >= -32 && dg <= 31 && dr - dg >= -8 && dr - dg <= 7 &&
                   db - dg >= -8 && db - dg <= 7) {
            if (o + 2 > limit)
                return 0;
            out[o++] = (uint8_t)(0x80 | (dg + 32));
            out[o++] = (uint8_t)((dr - dg + 8) << 4 | (db - dg + 8));
            lit = 0;
        } else {
            if (lit == 0 || lit == 63) {
                if (o + 1 > limit)
                    return 0;
                lit_at = o++;
                lit = 0;
            }
            if (o + bpp > limit)
                return 0;
            for (unsigned k = 0; k < bpp; k++)
                out[o++] = pixels[(size_t)i * bpp + k];
            out[lit_at] = (uint8_t)(0xC0 | lit);
            lit++;
        }
        prev = cur;
        i++;
    }
    return o;
}

int shade_wire_delta_decode(const uint8_t *in, size_t n, uint16_t count, shade_format f, uint8_t *pixels)
{
    const unsigned bpp = shade_format_bytes(f);
    chans prev = {{0, 0, 0}};
    size_t i = 0;
    uint32_t px = 0;
    while (i < n) {
        const uint8_t op = in[i++];
        const unsigned tag = op >> 6;
        if (tag == 0) { /* run */
            const uint32_t run = (op & 63u) + 1u;
            if (px + run > count)
                return -1;
            for (uint32_t k = 0; k < run; k++)
                put_chans(pixels + (size_t)(px++) * bpp, f, prev);
            continue;
        }
        if (tag == 3) { /* literal */
            if (op == 0xFF)
                return -1;
            const uint32_t lit = (op & 63u) + 1u;
            if (px + lit > count || i + (size_t)lit * bpp > n)
                return -1;
            for (uint32_t k = 0; k < lit; k++) {
                const uint8_t *p = in + i;
                chans c = get_chans(p, f);
                if (!put_chans(pixels + (size_t)px * bpp, f, c))
                    return -1;
                prev = c;
                px++;
                i += bpp;
            }
            continue;
        }
        if (px + 1 > count)
            return -1;
        chans c = prev;
        if (tag == 1) {
            if (f == SHADE_GRAY8) {
                c.c[0] += (int)(op & 63u) - 32;
            } else {
                c.c[0] += (int)((op >> 4) & 3u) - 2;
                c.c[1] += (int)((op >> 2) & 3u) - 2;
                c.c[2] += (int)(op & 3u) - 2;
            }
        } else {
            if (f == SHADE_GRAY8 || i >= n)
                return -1;
            const int dg = (int)(op & 63u) - 32;
            const uint8_t b2 = in[i++];
            c.c[0] += dg + (int)(b2 >> 4) - 8;
            c.c[1] += dg;
            c.c[2] += dg + (int)(b2 & 15u) - 8;
        }
        if (!put_chans(pixels + (size_t)px * bpp, f, c))
            return -1;
        prev = c;
        px++;
    }
    return px == count ? 0 : -1;
}
