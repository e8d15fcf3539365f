/* mesh.c - mesh validation, face normals and the textbook vertex normals. */
#include "frame.h"
#include "scanshade/mesh.h"

uint32_t shade_mesh_check(const shade_mesh *m)
{
    if (!m || !m->positions == !m->positions_q15 || !m->normals || !m->indices || m->vertex_count == 0 ||
        (m->positions_q15 && (m->extent_q16 <= 0 || m->extent_q16 > 256 * SHADE_ONE_Q16)) ||
        m->vertex_count > SHADE_MAX_VERTICES || m->polygon_count > (UINT32_C(1) << 24))
        return UINT32_MAX;
    if (!m->poly_start && (m->poly_size < 3 || m->poly_size > SHADE_MAX_POLY_VERTS))
        return UINT32_MAX;
    if (m->poly_start && m->poly_start[0] != 0)
        return UINT32_MAX;
    for (uint32_t p = 0; m->poly_start && p < m->polygon_count; p++)
        if (m->poly_start[p + 1] < m->poly_start[p] + 3 || m->poly_start[p + 1] - m->poly_start[p] > SHADE_MAX_POLY_VERTS)
            return p + 1;
    /* The polygons' indices lie one after another from 0: every one in one pass (run every
     * frame, so kept to a load and a compare each), and the first bad polygon found after. */
    const uint32_t total = m->poly_start ? m->poly_start[m->polygon_count] : m->polygon_count * m->poly_size;
#if UINTPTR_MAX > 0xFFFFFFFFu
    /* A 64-bit host takes four indices a load: each one's 2^16 - vertex_count + index, in a
     * 32-bit field of its own (the even and the odd ones apart), reaches bit 16 exactly when
     * the index is too big, and the fields' sums never carry into each other. */
    const uint64_t lanes = UINT64_C(0x0000FFFF0000FFFF),
                   bias = (UINT64_C(0x10000) - m->vertex_count) * UINT64_C(0x100000001);
    uint64_t over = 0;
    uint32_t i = 0;
    for (; i + 8 <= total; i += 8) {
        uint64_t w0, w1;
        memcpy(&w0, m->indices + i, 8);
        memcpy(&w1, m->indices + i + 4, 8);
        over |= ((w0 & lanes) + bias) | (((w0 >> 16) & lanes) + bias) | ((w1 & lanes) + bias) | (((w1 >> 16) & lanes) + bias);
    }
    for (; i < total; i++)
        over |= m->indices[i] + bias;
    if (!(over & UINT64_C(0x0001000000010000)))
        return 0;
#else
    /* four running maxima, so that the compares do not wait on each other */
    uint16_t t0 = 0, t1 = 0, t2 = 0, t3 = 0;
    uint32_t i = 0;
    for (; i + 4 <= total; i += 4) {
        const uint16_t *ix = m->indices + i;
        t0 = ix[0] > t0 ? ix[0] : t0, t1 = ix[1] > t1 ? ix[1] : t1;
        t2 = ix[2] > t2 ? ix[2] : t2, t3 = ix[3] > t3 ? ix[3] : t3;
    }
    for (; i < total; i++)
        t0 = m->indices[i] > t0 ? m->indices[i] : t0;
    t0 = t1 > t0 ? t1 : t0, t2 = t3 > t2 ? t3 : t2;
    const uint16_t top = t2 > t0 ? t2 : t0;
    if (top < m->vertex_count)
        return 0;
#endif
    for (uint32_t p = 0; p < m->polygon_count; p++) {
        const uint32_t first = shade_mesh_poly_first(m, p), n = shade_mesh_poly_count(m, p);
        for (uint32_t k = 0; k < n; k++)
            if (m->indices[first + k] >= m->vertex_count)
                return p + 1;
    }
    return 0; /* cannot happen: some polygon holds the index past the end */
}

void shade__face_normal_raw(const shade_mesh *m, uint32_t polygon, int64_t out[3])
{
    const uint32_t first = shade_mesh_poly_first(m, polygon), n = shade_mesh_poly_count(m, polygon);
    const shade_vec3 p0 = shade__mesh_point(m, m->indices[first]);
    int64_t d[SHADE_MAX_POLY_VERTS][3];
    int64_t big = 0;
    for (uint32_t k = 0; k < n; k++) {
        const shade_vec3 p = shade__mesh_point(m, m->indices[first + k]);
        d[k][0] = (int64_t)p.x - p0.x;
        d[k][1] = (int64_t)p.y - p0.y;
        d[k][2] = (int64_t)p.z - p0.z;
        for (int c = 0; c < 3; c++)
            big = d[k][c] > big ? d[k][c] : -d[k][c] > big ? -d[k][c] : big;
    }
    /* Keep each product under 2^56 so that a 32-gon's sum cannot overflow. */
    unsigned shift = 0;
    while ((big >> shift) > (INT64_C(1) << 28))
        shift++;
    int64_t nx = 0, ny = 0, nz = 0;
    for (uint32_t k = 1; k + 1 < n; k++) { /* Newell's sum as a fan of cross products */
        const int64_t ax = shade_asr64(d[k][0], shift), ay = shade_asr64(d[k][1], shift),
                      az = shade_asr64(d[k][2], shift);
        const int64_t bx = shade_asr64(d[k + 1][0], shift), by = shade_asr64(d[k + 1][1], shift),
                      bz = shade_asr64(d[k + 1][2], shift);
        nx += ay * bz - az * by;
        ny += az * bx - ax * bz;
        nz += ax * by - ay * bx;
    }
    out[0] = nx;
    out[1] = ny;
    out[2] = nz;
}

int shade_face_normal(const shade_mesh *m, uint32_t polygon, shade_vec3_q14 *out)
{
    int64_t n[3];
    shade__face_normal_raw(m, polygon, n);
    return shade_unit_q14(n[0], n[1], n[2], out);
}

shade_vec3_q14 shade__face_normal_fast(const shade_mesh *m, uint32_t polygon)
{
    int64_t raw[3];
    shade_vec3_q14 n;
    shade__face_normal_raw(m, polygon, raw);
    shade__unit_fast_q14(raw[0], raw[1], raw[2], &n);
    return n;
}

void shade_face_normals(const shade_mesh *m, shade_vec3_q14 *out)
{
    for (uint32_t p = 0; p < m->polygon_count; p++)
        out[p] = shade__face_normal_fast(m, p);
}

void shade_face_offsets(const shade_mesh *m, const shade_vec3_q14 *normals, int32_t *out)
{
    for (uint32_t p = 0; p < m->polygon_count; p++) {
        const shade_vec3 p0 = shade__mesh_point(m, m->indices[shade_mesh_poly_first(m, p)]);
        const shade_vec3_q14 n = normals[p];
        const int64_t ax = p0.x < 0 ? -(int64_t)p0.x : p0.x, ay = p0.y < 0 ? -(int64_t)p0.y : p0.y,
                      az = p0.z < 0 ? -(int64_t)p0.z : p0.z;
        /* |n . p0| < 2^14 sqrt(3) 2^31 and the rest below 2^35: the quotient fits 31 bits */
        const int64_t v = 2 * (ax + ay + az) - ((int64_t)n.x * p0.x + (int64_t)n.y * p0.y + (int64_t)n.z * p0.z);
        out[p] = (int32_t)shade_asr64(v + 65535, 16); /* the ceiling */
    }
}

void shade_vertex_normals(const shade_mesh *m, shade_normal_sum *sum, shade_vec3_q14 *out)
{
    for (uint32_t v = 0; v < m->vertex_count; v++)
        sum[v].x = sum[v].y = sum[v].z = 0;
    for (uint32_t p = 0; p < m->polygon_count; p++) {
        shade_vec3_q14 fn;
        if (shade_face_normal(m, p, &fn) != 0)
            continue; /* a zero-area polygon has no normal to contribute */
        const uint32_t first = shade_mesh_poly_first(m, p), n = shade_mesh_poly_count(m, p);
        for (uint32_t k = 0; k < n; k++) {
            uint32_t seen = 0; /* a vertex repeated within one polygon counts once */
            for (uint32_t j = 0; j < k; j++)
                seen |= m->indices[first + j] == m->indices[first + k];
            if (seen)
                continue;
            shade_normal_sum *s = &sum[m->indices[first + k]];
            s->x = shade_sat32((int64_t)s->x + fn.x);
            s->y = shade_sat32((int64_t)s->y + fn.y);
            s->z = shade_sat32((int64_t)s->z + fn.z);
        }
    }
    for (uint32_t v = 0; v < m->vertex_count; v++)
        shade_unit_q14(sum[v].x, sum[v].y, sum[v].z, &out[v]);
}
