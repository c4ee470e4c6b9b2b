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
// values are term_geometry's, bit for bit.
//
// In two phases per block of RC_GATHER_BLOCK entries. llvmpipe runs both sides of every
// branch on all 8 lanes (an if only masks), so a rejected entry used to pay for the kept
// one's strength fetch and its stores into the compacted arrays (private arrays indexed per
// lane: a loop over the lanes for each of the five words). The first phase only tests: one
// bit per entry in four registers (the loop counter is the same on every lane, so the word
// is picked by selects, not an index). The second goes through the set bits in increasing
// order and writes those terms, computed by the same expressions from the same words, so
// the compacted arrays hold the same floats in the same order as one pass over the list.
#define RC_GATHER_BLOCK 128u
bool gather_test(uint j, float u0, float u1)
{
    vec4 pr = NODE_PR(j);
    vec3 op = pr.xyz - ray_o;
    float c = dot(op, ray_d);
    vec3 perp = op - c * ray_d;
    float r2 = pr.w * pr.w, b2 = dot(perp, perp);
    float w = clamp(c, u0, u1) - c;
    bool keep = r2 - b2 - w * w > -1e-5 * r2;
#if RC_ANISO
    // pr.w bounds the support (a sphere around the ellipsoid): the test above rejects
    // what cannot reach the stretch; the same test on the ellipsoid's own quadratic
    // (u = umin + a (t - c)^2 < 1, the same margin in units of its support) decides
    float umin, ia;
    fs_aniso_ray(NODE_G0(j), NODE_G1(j), op, ray_d, c, umin, ia);
    w = clamp(c, u0, u1) - c;
    keep = keep && 1.0 - umin - w * w * ia > -1e-5;
#endif
    return keep;
}

// Writes kept entry j as compacted term nterm (gather_test said keep).
void gather_put(uint j)
{
    vec4 pr = NODE_PR(j);
    vec3 op = pr.xyz - ray_o;
    float c = dot(op, ray_d);
#if !RC_REVERSE
    term_node[term_bank + nterm] = j; // for shade(); the exit cast shades nothing
#endif
#if RC_ANISO
    float umin, ia;
    vec4 g1 = NODE_G1(j); // its w: the strength (field.glsl), the same float as sa.x
    fs_aniso_ray(NODE_G0(j), g1, op, ray_d, c, umin, ia);
    terms[nterm] = vec4(c, 1.0 - umin, ia, g1.w);
#else
    float s = NODE_SA(j).x;
    vec3 perp = op - c * ray_d;
    float r2 = pr.w * pr.w, b2 = dot(perp, perp);
    float ir2 = 1.0 / r2;
    terms[nterm] = vec4(c, 1.0 - b2 * ir2, ir2, s);
#endif
    nterm++;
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

void terms_gather(float u0, float u1)
{
    nterm = 0;
    overflow = false;
    n_over = 0;
    for (uint k0 = 0u; k0 < list_cnt; k0 += RC_GATHER_BLOCK) {
        uint kn = min(list_cnt - k0, RC_GATHER_BLOCK), last = list_off + list_cnt - 1u;
        uvec4 m = uvec4(0u);
        // two entries to an iteration, and two kept ones below: no more loop back edges
        // than one pass over the list (+1 a block), against llvmpipe's cap
        // (docs/raycast-aniso.md); past the block's end the last entry is read again and
        // not kept
        for (uint k = 0u; k < kn; k += 2u) {
            uint e = list_off + k0 + k, b = 0u;
            b |= gather_test(indices[e], u0, u1) ? 1u : 0u;
            b |= k + 1u < kn && gather_test(indices[min(e + 1u, last)], u0, u1) ? 2u : 0u;
            uint bits = b << (k & 31u), wd = k >> 5u;
            m.x |= wd == 0u ? bits : 0u;
            m.y |= wd == 1u ? bits : 0u;
            m.z |= wd == 2u ? bits : 0u;
            m.w |= wd == 3u ? bits : 0u;
        }
        int kept = bitCount(m.x) + bitCount(m.y) + bitCount(m.z) + bitCount(m.w);
        if (overflow || nterm + kept > RC_MAXT) {
            // counted on, for solve_split's next piece length; the arrays are not read
            // once overflowed (term_get goes to the list), so nothing more is written
            n_over += overflow ? kept : nterm + kept - RC_MAXT;
            overflow = true;
#if !RC_SPLIT
            break; // cannot happen with RC_SPLIT 0 (solve_segment counts it unproven)
#endif
            continue;
        }
        // two kept entries to an iteration, in increasing order
        for (int i = 0; i < kept; i += 2) {
            gather_put(indices[list_off + k0 + gather_pop(m)]);
            if (i + 1 < kept)
                gather_put(indices[list_off + k0 + gather_pop(m)]);
        }
    }
#if RC_SPLIT
    if (overflow)
        nterm = int(list_cnt);
#endif
}
