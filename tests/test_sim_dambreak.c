/* test_sim_dambreak.c: the surge front of a dam break.
 *
 * A column of width a = 0.1 m and height 2a (10 x 20 x 5 particles, a thin slab with
 * frictionless side walls) collapses into a dry tank 5a long. The front (the largest x of
 * any particle) must advance monotonically until it nears the far wall, and its speed over
 * every 10 ms interval must not exceed the Ritter front speed 2 sqrt(g H), H = 2a, of the
 * ideal (inviscid, frictionless, no surface tension) shallow-water dam break, the upper
 * bound for a real fluid. Surface tension is off, as in that ideal: with it the column's
 * corner particles are pulled inwards by ~1 % of the spacing before the surge starts.
 * Also reported: the front position against Martin & Moyce's scaling, x / a at
 * T = t sqrt(2 g / a). */
#include "check.h"
#include "test_sim_util.h"

static const char *scene_json =
    "{\"tank\": {\"min\": [0,0,0], \"max\": [0.5, 0.3, 0.05]},\n"
    " \"fluid\": [{\"box\": {\"min\": [0,0,0], \"max\": [0.1, 0.2, 0.05]}}],\n"
    " \"physics\": {\"friction\": 0, \"restitution\": 0.0, \"eos\": \"ideal\",\n"
    "              \"surface_tension\": 0}}\n";

int main(void)
{
    sph_world *w = sim_world_from_json(scene_json, 1000, 1, 2, SPH_NB_FLANN, NULL, NULL);
    const double a = 0.1, g = 9.81, ritter = 2.0 * sqrt(g * 2.0 * a);
    const double interval = 0.01, stop_at = 0.5 - 0.05;
    double last_x = 0.0, last_t = 0.0, max_speed = 0.0;
    int samples = 0, backwards = 0, too_fast = 0, ok = 1;
    for (uint32_t i = 0; i < w->n; i++)
        last_x = fmax(last_x, w->x[3 * i]);
    double next = interval;
    while (w->time < 0.5) {
        if (sim_run(w, 1)) {
            ok = 0;
            break;
        }
        if (w->time < next)
            continue;
        next += interval;
        double x = 0.0;
        for (uint32_t i = 0; i < w->n; i++)
            x = fmax(x, w->x[3 * i]);
        double speed = (x - last_x) / (w->time - last_t);
        samples++;
        if (x < last_x) {
            backwards++;
            fprintf(stderr, "front went back at t = %.3f: %.4f -> %.4f\n", w->time, last_x, x);
        }
        if (speed > ritter) {
            too_fast++;
            fprintf(stderr, "front at t = %.3f: speed %.3f m/s above Ritter's %.3f\n", w->time,
                    speed, ritter);
        }
        max_speed = fmax(max_speed, speed);
        if (samples % 5 == 0)
            printf("t = %.3f s  T = %.2f  front x/a = %.3f  speed %.3f m/s\n", w->time,
                   w->time * sqrt(2 * g / a), x / a, speed);
        last_x = x;
        last_t = w->time;
        if (x >= stop_at)
            break;
    }
    CHECK(ok, "the dam break blew up at step %llu", (unsigned long long)w->step);
    CHECK(last_x >= stop_at, "expected the front to reach x = %.2f within 0.5 s, got %.3f", stop_at,
          last_x);
    CHECK(backwards == 0, "expected a monotonic front, it went back %d times", backwards);
    CHECK(too_fast == 0, "expected speed <= Ritter %.3f m/s, exceeded %d times (max %.3f)", ritter,
          too_fast, max_speed);
    printf("max front speed %.3f m/s = %.2f of Ritter's %.3f m/s, %d samples\n", max_speed,
           max_speed / ritter, ritter, samples);
    sph_world_destroy(w);
    return test_finish("test_sim_dambreak");
}
