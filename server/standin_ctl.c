/* STAND-IN: delete this file when core/ctl.c lands in main (branch controller owns it).
 *
 * standin_ctl.c - a procedural walk implementing core/ctl.h so that the server, protocol and
 * tests can run before the real IPM + GPDM controller is merged. It is NOT the method: a
 * fixed-speed walker that turns toward the commanded heading at a bounded rate, swings its
 * legs and arms sinusoidally, alternates the stance foot every half cycle and follows the
 * terrain height under the root. It ignores the model and the mode. Nothing in server/
 * depends on this file beyond ctl.h.
 */
#define _POSIX_C_SOURCE 200809L
#if defined(__has_include)
#if __has_include("../core/ctl.c")
#error "core/ctl.c exists now: delete server/standin_ctl.c"
#endif
#endif

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "ctl.h"
#include "terrain.h"

#define PI_ 3.14159265358979323846

enum { STANDIN_SPEED_CM = 110 };         /* 1.1 m/s */
static const double standin_cycle = 1.1; /* s per two steps */
static const double standin_turn = 1.6;  /* rad/s */
static const double standin_pelvis = 0.83;

struct ctl {
    ctl_config cfg;
    const terrain *terr;
    double x, z, heading, desired, ground, t;
    uint64_t frames, steps;
    int stance;
};

/* Benchmark knob of the stand-in only: STRIDE_STANDIN_COST_US=N makes every step spin N
 * microseconds, to measure how the server spreads a costly controller over its worker threads
 * before the real one exists. Read once at the first create. */
static double standin_cost_s = -1.0;

void ctl_config_default(ctl_config *cfg)
{
    cfg->fps = 36.0;
    cfg->mode = CTL_MODE_FULL;
    cfg->seed = 0;
}

st_status ctl_create(const gpdm_model *model, const terrain *terr, const ctl_config *cfg, ctl **out,
                     st_error *err)
{
    (void)model;
    if (!cfg || !out)
        return st_fail(err, ST_EINVAL, 0, "ctl_create: NULL argument");
    if (!(cfg->fps >= 36.0 && cfg->fps <= 120.0))
        return st_fail(err, ST_ERANGE, 0, "ctl_create: fps %g outside 36..120", cfg->fps);
    if (standin_cost_s < 0.0) {
        const char *e = getenv("STRIDE_STANDIN_COST_US");
        standin_cost_s = e ? atof(e) * 1e-6 : 0.0;
    }
    ctl *c = calloc(1, sizeof *c);
    if (!c)
        return st_fail(err, ST_ENOMEM, 0, "ctl_create: out of memory");
    c->cfg = *cfg;
    c->terr = terr;
    ctl_reset(c);
    *out = c;
    return ST_OK;
}

void ctl_destroy(ctl *c)
{
    free(c);
}

st_status ctl_set_direction(ctl *c, double dx, double dz)
{
    if (!isfinite(dx) || !isfinite(dz) || hypot(dx, dz) < 1e-9)
        return ST_EINVAL;
    return ctl_set_heading(c, atan2(dx, dz));
}

st_status ctl_set_heading(ctl *c, double heading)
{
    if (!isfinite(heading))
        return ST_EINVAL;
    c->desired = heading;
    return ST_OK;
}

void ctl_set_terrain(ctl *c, const terrain *terr)
{
    c->terr = terr;
}

void ctl_reset(ctl *c)
{
    c->x = c->z = c->heading = c->desired = c->t = 0.0;
    c->ground = 0.0;
    c->frames = c->steps = 0;
    c->stance = SKEL_LEFT;
}

static double wrap_pi(double a)
{
    return a - 2.0 * PI_ * floor((a + PI_) / (2.0 * PI_));
}


static void standin_spin(void)
{
    if (standin_cost_s <= 0.0)
        return;
    struct timespec a, b;
    clock_gettime(CLOCK_MONOTONIC, &a);
    do
        clock_gettime(CLOCK_MONOTONIC, &b);
    while ((double)(b.tv_sec - a.tv_sec) + (double)(b.tv_nsec - a.tv_nsec) * 1e-9 < standin_cost_s);
}

st_status ctl_step(ctl *c, ctl_frame *out)
{
    standin_spin();
    double dt = 1.0 / c->cfg.fps;
    double turn = wrap_pi(c->desired - c->heading);
    double lim = standin_turn * dt;
    c->heading += turn > lim ? lim : (turn < -lim ? -lim : turn);
    double v = STANDIN_SPEED_CM / 100.0;
    c->x += v * dt * sin(c->heading);
    c->z += v * dt * cos(c->heading);
    c->t += dt;

    double phase = fmod(c->t / standin_cycle, 1.0); /* 0..1: left stance then right stance */
    int stance = phase < 0.5 ? SKEL_LEFT : SKEL_RIGHT;
    if (stance != c->stance)
        c->steps++;
    c->stance = stance;
    double w = 2.0 * PI_ * phase;

    /* Follow the ground with a lag, as a stand-in for stepping onto treads. */
    double g = terrain_height(c->terr, c->x, c->z);
    double k = dt * 6.0;
    c->ground += (g - c->ground) * (k > 1.0 ? 1.0 : k);

    memset(out, 0, sizeof *out);
    double *q = out->dof;
    q[SKEL_ROOT_X] = c->x;
    q[SKEL_ROOT_Y] = c->ground + standin_pelvis + 0.02 * cos(2.0 * w);
    q[SKEL_ROOT_Z] = c->z;
    q[SKEL_ROOT_YAW] = c->heading;
    q[SKEL_ROOT_PITCH] = 0.04;
    q[SKEL_ROOT_ROLL] = 0.03 * sin(w);
    /* Legs: flexion is negative forward (Rx turns -Y toward -Z for positive angles). */
    double swing = 0.45;
    q[6] = -swing * sin(w);                      /* hip l */
    q[9] = 0.6 * fmax(0.0, sin(w - 0.5 * PI_));  /* knee l, bent in its swing */
    q[10] = 0.2 * sin(w);                        /* ankle l */
    q[12] = swing * sin(w);                      /* hip r */
    q[15] = 0.6 * fmax(0.0, sin(w + 0.5 * PI_)); /* knee r */
    q[16] = -0.2 * sin(w);                       /* ankle r */
    q[18] = 0.05;                                /* spine flex */
    q[20] = -0.1 * sin(w);                       /* spine twist, against the pelvis */
    q[23] = 0.35 * sin(w);                       /* shoulder l, against the left leg */
    q[24] = 0.1;
    q[26] = -0.3; /* elbow l */
    q[27] = -0.35 * sin(w);
    q[28] = -0.1;
    q[30] = -0.3;

    out->stance = stance;
    double ds = 0.06; /* double support around each switch */
    int both = phase < ds || fabs(phase - 0.5) < ds || phase > 1.0 - ds;
    out->contact[SKEL_LEFT] = stance == SKEL_LEFT || both;
    out->contact[SKEL_RIGHT] = stance == SKEL_RIGHT || both;
    out->com[0] = c->x;
    out->com[1] = q[SKEL_ROOT_Y] + 0.1;
    out->com[2] = c->z;
    double side = stance == SKEL_LEFT ? 0.1 : -0.1;
    double s = sin(c->heading), co = cos(c->heading);
    out->foot_current[0] = c->x + side * co;
    out->foot_current[1] = c->ground;
    out->foot_current[2] = c->z - side * s;
    out->foot_next[0] = c->x - side * co + 0.3 * s;
    out->foot_next[1] = c->ground;
    out->foot_next[2] = c->z + side * s + 0.3 * co;
    out->heading = c->heading;
    out->desired_heading = c->desired;
    out->step_index = c->steps;
    out->frame_index = c->frames++;
    out->time = c->t;
    return ST_OK;
}
