// rc_gather.glsl: a segment's gather (terms_gather), which compacts the node's list to the
// terms whose support the segment crosses, into rc_solve.glsl's arrays (terms, term_node,
// nterm, overflow, n_over). Included after rc_solve.glsl and before rc_segment.glsl by
// rc_cast.frag and rc_pixel.comp, with the same switches (docs/raycast.md, "The cost of
// one segment").

// Compacts the node's list to the terms whose support the stretch [u0, u1] of the ray
// crosses. Support j meets it where R^2 - b^2 - w^2 > 0 (b the ray's distance from p_j, w
// the distance from the closest approach c to [u0, u1]): squared distances, so a rejected
// entry costs no division and no root, and its strength is never read. The test keeps a
// margin of 1e-5 R^2, far above the rounding of either side, so every term that a pass can
// see positive (q = alpha - (u - c)^2 / R^2 > 0 at some u of the stretch) is kept; a term
// kept without one adds exactly 0 to every sum and bound (they test q > 0). The kept terms'
// values are term_geometry's, bit for bit (both are term_pack's).
//
// In two phases per block of RC_GATHER_BLOCK entries. llvmpipe runs both sides of every
// branch on all 8 lanes (an if only masks), so whatever a loop's body holds, every entry
// pays. The first phase only tests the support's sphere (radius pr.w: around the ellipsoid
// with RC_ANISO), one bit per entry in four registers (the loop counter is the same on
// every lane, so the word is picked by selects, not an index), reading the list four
// entries to a load (indices4, from the aligned word). The second goes through the set
// bits, the candidates, in increasing order: with RC_ANISO it reads the matrix and tests
// the ellipsoid's own quadratic, with the same expressions the term needs, and writes the
// term; nterm moves only for a kept one. So the matrix is read for the ~40 % of a list
// whose spheres reach the segment, not for all of it (10k replay: 104 entries, 43
// candidates, 30 kept per segment), and the compacted arrays hold the same floats in the
// same order as one pass over the list that tested both.
#define RC_GATHER_BLOCK 124u // + up to 3 places before it: 128 bits
// The first phase's test: whether entry j's support sphere (radius pr.w, around the
// ellipsoid with RC_ANISO) reaches the stretch.
bool gather_test(uint j, float u0, float u1)
{
    vec4 pr = NODE_PR(j);
    vec3 op = pr.xyz - ray_o;
    float c = dot(op, ray_d);
    vec3 perp = op - c * ray_d;
    float r2 = pr.w * pr.w, b2 = dot(perp, perp);
    float w = clamp(c, u0, u1) - c;
    return r2 - b2 - w * w > -1e-5 * r2;
}

// The second phase: entry j (its sphere reaches the stretch) as compacted term nterm when
// its support does (RC_ANISO: the same test on the ellipsoid's own quadratic, u = umin +
// a (t - c)^2 < 1, the same margin in units of its support; spheres: the first test was
// the whole test). Writes the slot whether or not it keeps the term (a store a lane skips
// costs the same on llvmpipe); nterm moves only for a kept one, so a rejected entry's
// words are overwritten by the next. Once RC_MAXT terms are kept (an overflow if one more
// is), nterm goes on counting and the arrays' spare slot takes every later write.
bool gather_put(uint j, float u0, float u1)
{
    int slot = min(nterm, RC_MAXT);
    vec4 pr = NODE_PR(j);
    vec3 op = pr.xyz - ray_o;
    float c = dot(op, ray_d);
#if !RC_REVERSE
    term_node[term_bank + slot] = j; // for shade(); the exit cast shades nothing
#endif
#if RC_ANISO
    float umin, ia;
    vec4 g1 = NODE_G1(j); // its w: the strength (field.glsl), the same float as sa.x
    fs_aniso_ray(NODE_G0(j), g1, op, ray_d, c, umin, ia);
    float w = clamp(c, u0, u1) - c;
    bool keep = 1.0 - umin - w * w * ia > -1e-5;
    terms[slot] = term_pack(c, 1.0 - umin, ia, g1.w);
#else
    bool keep = true;
    float s = NODE_SA(j).x;
    vec3 perp = op - c * ray_d;
    float r2 = pr.w * pr.w, b2 = dot(perp, perp);
    float ir2 = 1.0 / r2;
    terms[slot] = term_pack(c, 1.0 - b2 * ir2, ir2, s);
#endif
    nterm += keep ? 1 : 0;
    return keep;
}

// The lowest set bit of m (not all zero): its place, and m without it.
uint gather_pop(inout uvec4 m)
{
    bool x = m.x != 0u, y = !x && m.y != 0u, z = !x && !y && m.z != 0u;
    uint v = x ? m.x : (y ? m.y : (z ? m.z : m.w));
    uint k = uint(findLSB(v)) + (x ? 0u : (y ? 32u : (z ? 64u : 96u)));
    v &= v - 1u;
    m.x = x ? v : m.x;
    m.y = y ? v : m.y;
    m.z = z ? v : m.z;
    m.w = !x && !y && !z ? v : m.w;
    return k;
}

// Phase one's bits for four consecutive entries w4 at the block's aligned places p0 to
// p0 + 3 (the entries of the block are at places [lo, hi)): a place outside it tests node
// 0 and is not kept.
uint gather_test4(uvec4 w4, uint p0, uint lo, uint hi, float u0, float u1)
{
    uint b = 0u;
    for (int i = 0; i < 4; i++) {
        uint p = p0 + uint(i);
        bool in_block = p >= lo && p < hi;
        bool t = gather_test(in_block ? w4[i] : 0u, u0, u1);
        b |= t && in_block ? 1u << uint(i) : 0u;
    }
    return b;
}

void terms_gather(float u0, float u1)
{
    nterm = 0;
    uint n_idx = uint(indices.length());
    for (uint k0 = 0u; k0 < list_cnt; k0 += RC_GATHER_BLOCK) {
        // the block's entries, [base, base + kn), read four to a load from the aligned
        // word at al: place p is entry al + p, and the block holds places [lead, lead + kn)
        uint kn = min(list_cnt - k0, RC_GATHER_BLOCK), base = list_off + k0;
        uint al = base & ~3u, lead = base - al, np = lead + kn;
        // the words wholly inside the buffer; the last few entries of the buffer's last
        // list may follow them (one at a time below)
        uint nw = min((np + 3u) >> 2, (n_idx - al) >> 2);
        uvec4 m = uvec4(0u);
        // one word (four entries) to an iteration: fewer loop back edges than a pass over
        // the list, against llvmpipe's cap (docs/raycast-aniso.md)
        for (uint q = 0u; q < nw; q++) {
            uint p0 = 4u * q;
            uint bits = gather_test4(LIST4_AT((al >> 2) + q), p0, lead, np, u0, u1) << (p0 & 31u);
            uint wd = p0 >> 5u;
            m.x |= wd == 0u ? bits : 0u;
            m.y |= wd == 1u ? bits : 0u;
            m.z |= wd == 2u ? bits : 0u;
            m.w |= wd == 3u ? bits : 0u;
        }
        for (uint p = max(4u * nw, lead); p < np; p++) {
            uint bits = gather_test(LIST_AT(al + p), u0, u1) ? 1u << (p & 31u) : 0u;
            uint wd = p >> 5u;
            m.x |= wd == 0u ? bits : 0u;
            m.y |= wd == 1u ? bits : 0u;
            m.z |= wd == 2u ? bits : 0u;
            m.w |= wd == 3u ? bits : 0u;
        }
        // the candidates in increasing order, two to an iteration
        int cand = bitCount(m.x) + bitCount(m.y) + bitCount(m.z) + bitCount(m.w);
        for (int i = 0; i < cand; i += 2) {
            gather_put(LIST_AT(al + gather_pop(m)), u0, u1);
            if (i + 1 < cand)
                gather_put(LIST_AT(al + gather_pop(m)), u0, u1);
        }
    }
    // more kept terms than the arrays hold: counted (n_over, for solve_split's next piece
    // length), and the arrays are not read (term_get goes to the list)
    overflow = nterm > RC_MAXT;
    n_over = max(nterm - RC_MAXT, 0);
#if RC_SPLIT
    if (overflow)
        nterm = int(list_cnt);
#endif
}
