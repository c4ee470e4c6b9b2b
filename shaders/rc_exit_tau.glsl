// rc_exit_tau.glsl: the coarse exit's tolerance (rc_pixel.comp, RC_EXIT_COARSE; docs/water.md,
// "The colour's contrast"): the exit error at thickness L that moves the composited colour
// by at most u_exit_quanta steps of 1/255.
// rc_pixel.comp includes rc_palette.glsl before this file (the colours bounded here).
uniform vec3 u_exit_sigma;
uniform float u_exit_quanta;
// What the thickness can move (docs/water.md, "The colour's contrast"): the compositing's
// colour is (1 - F) (behind e^(-sigma L) + body (1 - e^(-sigma L))) + F refl + spec, so per
// channel |d colour / d L| = (1 - F) |behind - body| sigma e^(-sigma L), with F >= 0.02 and
// body = b (0.4 .. 1). u_exit_behind = 1 where nothing but the floor or the sky lies behind
// the fluid (no obstacles: rc_passes.c), both seen through the tank's far wall or not; then
// behind lies in the box below and |behind - body| is bounded by its far corner. Otherwise
// the bound is 1 (colours lie in [0, 1]). u_behind_floor: the compositing draws the floor
// (u_floor may be off for the walk, whose floor below every support ends nothing).
uniform int u_exit_behind;
uniform int u_behind_floor;

vec3 behind_contrast(vec3 d)
{
    if (u_exit_behind == 0)
        return vec3(1.0);
    vec3 lo, hi;
    bool fl = false;
    if (u_behind_floor != 0 && d.y < 0.0 && u_eye.y > u_floor_y) {
        vec3 p = u_eye + (u_floor_y - u_eye.y) / d.y * d;
        fl = p.x >= u_floor_rect.x && p.x <= u_floor_rect.z && p.z >= u_floor_rect.y &&
             p.z <= u_floor_rect.w;
    }
    if (fl) { // floor_colour: the lit floor, towards its grid lines by up to 0.8
        vec3 lit = PAL_FLOOR * (0.55 + 0.45 * PAL_LIGHT.y);
        vec3 line = mix(lit, PAL_FLOOR_LINE, PAL_FLOOR_LINE_MIX);
        lo = min(lit, line);
        hi = max(lit, line);
    } else { // sky: between the horizon and the zenith, or the horizon and below
        vec3 hor = PAL_SKY_HORIZON, far = d.y >= 0.0 ? PAL_SKY_ZENITH : PAL_SKY_BELOW;
        lo = min(hor, far);
        hi = max(hor, far);
    }
    // the far wall (SCENE 2): tinted by 0.10, then towards its edge lines by up to 0.6
    lo = min(lo, mix(lo, PAL_GLASS, PAL_FAR_GLASS_MIX));
    hi = max(hi, mix(hi, PAL_GLASS, PAL_FAR_GLASS_MIX));
    lo = min(lo, mix(lo, PAL_FAR_EDGE, PAL_FAR_EDGE_MIX));
    hi = max(hi, mix(hi, PAL_FAR_EDGE, PAL_FAR_EDGE_MIX));
    const vec3 b = PAL_WATER_BODY;
    return 0.98 * max(hi - 0.4 * b, b - lo);
}

// tau at thickness L on the ray d: min over the channels of q e^(sigma L) / (sigma k), k the
// contrast bound above.
float exit_tau(float L, vec3 d)
{
    vec3 sl = u_exit_sigma * L;
    vec3 tau3 = exp(min(sl, vec3(80.0))) / max(u_exit_sigma * behind_contrast(d), vec3(1e-30));
    return u_exit_quanta / 255.0 * min(min(tau3.x, tau3.y), tau3.z);
}
