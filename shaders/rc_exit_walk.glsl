// rc_exit_walk.glsl: the tiles' exit walk (exit_walk), the water look's exit cast on one
// pixel: its tile's list walked from the end by reversed solves. Included by rc_pixel.comp
// with RC_TILES and RC_REVERSE, after the tiles' buffers, u_tile_tex, tile_ball_segment and
// the solver; exact (docs/water.md), for the exact exit and for the coarse exit's samples and
// refined pixels alike.
// The exit cast: the tile's list walked from its end. tile_exit[e] bounds the exit t1 of
// entry e and of every entry before it, so once it is not beyond the farthest exit found,
// no remaining ball can hold a farther one.
//
// The proven stretch (mirror of the first-crossing walk's). A reversed solve of [a, t1]
// that finds the exit x proves (x, t1] free of fluid, one that finds none the whole
// [a, t1] (the safe solver on exact terms). The walk keeps one such interval [plo, phi]
// (empty while phi < plo); a ball whose clipped segment [max(t0, best), t1] lies inside
// it cannot hold a farther exit and is not solved, and once plo <= best and phi reaches
// the remaining balls' exit bound the walk is over. Most pixels then solve one ball: the
// first met from the back usually has the largest t1, and its exit x leaves [x, t1]
// proven, which holds every later ball's clipped segment. Exact: only proven stretches are
// skipped, and the last exit lies in some ball whose reversed search finds it.
//
// The first walk's hit t_hit (0: none) starts the walk as if it were an exit found: the
// ray's last exit lies beyond its first crossing into the fluid, so no ball ending at or
// before t_hit is solved and every segment is clipped to start at t_hit (shorter reversed
// searches over fewer gathered terms). The ball holding the last exit t_e > t_hit still
// holds it after the clip, so its reversed search still finds it. No exit found beyond the
// hit: 0, as before (a ray grazing the surface; the compositing reads no thickness).
//
// The floor. The compositing absorbs over min(t_exit, t_solid) - t_hit, so where the ray
// meets the opaque floor at t_f (the same plane, rc_floor_plane) every exit beyond t_f reads
// as t_f. So the walk returns t_f (i) when the floor point lies in the fluid (the last exit
// is beyond it), tested first, over the list of a ball that holds that point, before any
// segment is solved, and (ii) as soon as an exit at or beyond t_f is found; otherwise
// min(exit, t_f). On the dam break most rays through the sheet end in the floor inside the
// fluid (the kernels reach below the lowest particles), and there the test replaces the
// reversed solves. The target then holds min(t_exit, t_f), not the exit: the same thickness.
layout(r32f, binding = 5) uniform readonly image2D u_hit_t;
uniform int u_floor; // rc_floor_plane: 1 where the compositing draws the floor
uniform float u_floor_y;
uniform vec4 u_floor_rect; // (x0, z0, x1, z1)

// Where the ray meets that floor (+inf: nowhere): the compositing's own test (rc_compose.frag,
// solids).
float floor_t(vec3 d)
{
    if (u_floor != 0 && d.y < 0.0 && u_eye.y > u_floor_y) {
        float t = (u_floor_y - u_eye.y) / d.y;
        vec3 p = u_eye + t * d;
        if (p.x >= u_floor_rect.x && p.x <= u_floor_rect.z && p.z >= u_floor_rect.y &&
            p.z <= u_floor_rect.w)
            return t;
    }
    return uintBitsToFloat(0x7F800000u);
}

// The first ball. The list's order is by entry key, not by how far this ray's segment
// reaches, and when the ball met first from the back does not reach farthest, its solve
// leaves the farther one's segment unproven and the pixel solves a second ball: on the 10k
// dam break 30-32 % of the coarse exit's samples did, and nearly every SIMD group of eight
// had such a lane. So the first ball solved is the farthest-reaching (largest t1) of the first
// RC_EXIT_AHEAD candidates from the back (entries whose segment reaches beyond the bound;
// at most 4 RC_EXIT_AHEAD entries looked at). When its solve finds an exit x, every other
// candidate seen ends at or before its t1 and, clipped, starts at or after x, inside what
// that solve proved (and the entries seen that were no candidates stay none: the bound only
// grows), so the walk goes on below them; otherwise it starts from the end as
// before. Only what a solve proved is skipped, so the exit is exact as before: the order of
// the solves changes, not what is proven. 8: docs/water.md, "The first ball" (2 and 4 solve
// more, 16 no fewer and scans longer).
#define RC_EXIT_AHEAD 8
// The lookahead stops once the exit key of the next entry is not beyond the pick's t1
// (tenth round): the key bounds the t1 of that entry and of every earlier one on this ray, so
// none of them could replace the pick (only a larger t1 does), and once the pick's solve finds
// an exit x, each of them, clipped, lies inside [x, t1], which that solve proved; the walk
// then ends at once (its own scan meets a key within the proven stretch). The solves are the
// same as with the full window, so the exit is the same to the bit; only fewer entries are
// looked at. 0 looks at the whole window as before (for measuring).
#ifndef RC_EXIT_STOP
#define RC_EXIT_STOP 1
#endif

// The scan of exit_walk: down the tile's list from e to the next ball to solve (its node n
// and segment [t0, t1]); false when there is none. With RC_PROVES the first call looks
// ahead (RC_EXIT_AHEAD) and says in picked whether its ball came from the lookahead. The
// solve stays out of this loop (main_tiles).
bool exit_scan(vec3 d, uint e0, inout uint e, float best, float plo, float phi, out uint n,
               out float t0, out float t1
#if RC_PROVES
               , inout bool first, inout uint fa, inout uint ahead, out bool picked
#endif
)
{
    bool found = false;
    n = 0u;
    t0 = 0.0;
    t1 = 0.0;
#if RC_PROVES
    picked = first;
    for (uint s = 0u; first && s < 4u * uint(RC_EXIT_AHEAD) && fa > e0; s++) {
        fa--;
        // the key bounds the t1 of entry fa and of every earlier one: none can reach beyond
        // the pick's t1 (RC_EXIT_STOP), so looking on would not change the pick
        float k = TILE_EXIT(fa);
        if (!(k > best) || (RC_EXIT_STOP != 0 && found && !(k > t1)))
            break;
        uint na = TILE_NODE(texelFetch(u_tile_tex, int(fa)).x);
        float a0, a1;
        if (tile_ball_segment(na, d, a0, a1) && a1 > best) {
            if (!found || a1 > t1) {
                n = na;
                t0 = a0;
                t1 = a1;
            }
            found = true;
            first = --ahead > 0u;
        }
    }
    picked = picked && found; // the lookahead's pick: [fa, end) looked at
    first = false;
#endif
    while (e > e0 && !found) {
        e--;
        float k = TILE_EXIT(e);
        bool over = !(k > best);
#if RC_PROVES
        over = over || (plo <= best && phi >= k);
#endif
        if (over) {
            e = e0;
            break;
        }
        n = TILE_NODE(texelFetch(u_tile_tex, int(e)).x);
        found = tile_ball_segment(n, d, t0, t1) && t1 > best;
#if RC_PROVES
        found = found && !(plo <= max(t0, best) && t1 <= phi);
#endif
    }
    return found;
}

// t_guess (0: none): where the caller expects the exit, for the searches' first windows
// (rc_solve.glsl, solve_guess; speed only).
float exit_walk(uint tile, vec3 d, float t_hit, float t_guess, inout uint solved,
                inout uint iters)
{
    uint e0 = tile_off[tile], e = tile_off[tile + 1u];
    float best = max(t_hit, 0.0); // the farthest exit so far, or the hit: the clip
    bool any = false;
    float plo = 1.0, phi = 0.0;
    uint ahead = uint(RC_EXIT_AHEAD);
    float lim = floor_t(d);
    // one return at the end: lanes of the coarse exit that returned early here did not come
    // back for the stores after the call (llvmpipe, seen as wrong samples)
    bool done = false;
#if RC_AMBIENT == 0
    if (lim > best && lim < uintBitsToFloat(0x7F800000u)) {
        // a ball that holds the floor point: the last one in the list with t0 < lim < t1
        bool held = false;
        uint f = e, n = 0u;
        while (f > e0 && !held) {
            f--;
            if (!(TILE_EXIT(f) > lim))
                break; // this ball and every earlier one end before the floor
            n = TILE_NODE(texelFetch(u_tile_tex, int(f)).x);
            float t0, t1;
            held = tile_ball_segment(n, d, t0, t1) && t0 < lim && t1 > lim;
        }
        if (held) {
            uvec2 rg = RC_RANGE(n);
            list_off = rg.x;
            list_cnt = rg.y;
            done = inside_at(u_eye + lim * d);
        }
    }
#endif
#if RC_PROVES
    bool first = !done; // the first ball to solve: see RC_EXIT_AHEAD
    uint fa = e;
    bool picked = false;
#endif
    // A scan, then turns of a solve and a scan while a ball is found. The test comes last in
    // the turn, as in the first walk (rc_pixel.comp, main): llvmpipe leaves a loop only at the
    // end of a turn that no lane is left in, so with the test in the middle (scan, test,
    // solve) the last turn ran the inlined solver once more with every lane gone.
    uint n = 0u;
    float t0 = 0.0, t1 = 0.0;
    bool found = !done && exit_scan(d, e0, e, best, plo, phi, n, t0, t1
#if RC_PROVES
                                    , first, fa, ahead, picked
#endif
    );
    if (found) {
        do {
            float a = max(t0, best);
            uvec2 rg = RC_RANGE(n);
            list_off = rg.x;
            list_cnt = rg.y;
            solve_guess = t_guess > 0.0 ? t1 - t_guess : -1.0; // reversed: u from t1
            float u = solve_segment(d, a, t1, NODE_PR(n).w);
            solve_guess = -1.0;
            solved++;
            iters += uint(iters_used);
            bool stop = false;
            if (u >= 0.0) {
#if RC_PROVES
                // every other candidate the lookahead saw ends at or before t1 and now starts
                // at or after the exit found: inside what this solve proved, so not looked at
                // again
                if (picked)
                    e = fa;
#endif
                best = max(best, t1 - u);
                any = true;
                stop = best >= lim; // an exit at or beyond the floor: the thickness ends there
            }
#if RC_PROVES
            if (u >= 0.0 || u == -1.0) {
                float lo = u >= 0.0 ? t1 - u : a; // [lo, t1] proven free of fluid
                if (phi < plo || (lo <= best && (t1 < plo || lo > phi))) {
                    plo = lo; // empty, or disjoint and reaching down to the exit: replace
                    phi = t1;
                } else if (lo <= phi && t1 >= plo) {
                    plo = min(plo, lo);
                    phi = max(phi, t1);
                }
            }
#endif
            found = !stop && exit_scan(d, e0, e, best, plo, phi, n, t0, t1
#if RC_PROVES
                                       , first, fa, ahead, picked
#endif
            );
        } while (found);
    }
    return done ? lim : (any ? min(best, lim) : 0.0);
}
