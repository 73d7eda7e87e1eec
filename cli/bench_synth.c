/* bench_synth.c - `stride bench synth`: one session, one core, every ctl_step timed.
 *
 * The session walks a steering pattern: by default a seeded random new heading every 2 to 6
 * s (turns up to 180 degrees either way), or the events of a walk script (--script), looped
 * with a reset when the walk is longer than the script. The first second is warm-up and not
 * counted. The thread is pinned to the CPU it starts on and BLAS runs single-threaded, so the
 * figure is per core. Frames per second per core is 1 / mean wall time per frame; the CPU
 * time of the thread is printed beside it, since on a shared machine the two differ.
 */
#define _GNU_SOURCE /* sched_setaffinity, sched_getcpu */
#include "bench_synth.h"

#include <math.h>
#include <sched.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "args.h"
#include "ctl.h"
#include "gpdm.h"
#include "mat.h"
#include "modelio.h"
#include "stopwatch.h"
#include "terrain.h"
#include "walk_run.h"
#include "walk_script.h"

static void synth_usage(FILE *out)
{
    fprintf(out, "usage: stride bench synth [options]\n\n"
                 "Times the controller: one session on one core (pinned, single-threaded BLAS),\n"
                 "every ctl_step measured. Prints microseconds per output frame (mean, p50, p99,\n"
                 "max) and frames per second per core. The walk follows a seeded random steering\n"
                 "pattern (a new heading every 2-6 s), or the events of a walk script.\n\n"
                 "options:\n"
                 "  --model FILE    trained model (default data/models/default.gpdm; not read in\n"
                 "                  ipm-only mode)\n"
                 "  --mode M        full (default), ipm-only or gpdm-only\n"
                 "  --seconds S     walk length in simulated seconds (default 120), 2..3600\n"
                 "  --script FILE   steer with this walk script instead (looped)\n"
                 "  --fps N         output frame rate, 36..120 (default 36)\n"
                 "  --seed N        steering and controller seed (default 1)\n"
                 "  -h, --help      this help\n");
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* splitmix64: the steering pattern's random numbers. */
static double synth_rand(uint64_t *s)
{
    uint64_t z = (*s += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    z ^= z >> 31;
    return (double)(z >> 11) * (1.0 / 9007199254740992.0);
}

int bench_synth(int argc, char **argv)
{
    const char *model_path = NULL, *mode_name = "full", *script_path = NULL;
    double seconds = 120.0;
    ctl_config cfg;
    ctl_config_default(&cfg);
    cfg.fps = 36.0;
    cfg.seed = 1;
    cfg.latent_var = 0; /* as `stride serve` runs the controller */
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i], *val = i + 1 < argc ? argv[i + 1] : NULL;
        if (strcmp(a, "-h") == 0 || strcmp(a, "--help") == 0) {
            synth_usage(stdout);
            return 0;
        }
        int bad = 0;
        if (!val && a[0] == '-') {
            fprintf(stderr, "stride bench synth: %s needs a value\n", a);
            return 2;
        }
        if (strcmp(a, "--model") == 0)
            model_path = val;
        else if (strcmp(a, "--mode") == 0)
            mode_name = val;
        else if (strcmp(a, "--script") == 0)
            script_path = val;
        else if (strcmp(a, "--seconds") == 0)
            bad = args_double(val, 2.0, 3600.0, &seconds);
        else if (strcmp(a, "--fps") == 0)
            bad = args_double(val, 36.0, 120.0, &cfg.fps);
        else if (strcmp(a, "--seed") == 0)
            bad = args_u64(val, &cfg.seed);
        else {
            fprintf(stderr, "stride bench synth: unknown option '%s'\n\n", a);
            synth_usage(stderr);
            return 2;
        }
        if (bad) {
            fprintf(stderr, "stride bench synth: bad value '%s' for %s\n", val, a);
            return 2;
        }
        i++;
    }
    if (strcmp(mode_name, "full") == 0)
        cfg.mode = CTL_MODE_FULL;
    else if (strcmp(mode_name, "ipm-only") == 0)
        cfg.mode = CTL_MODE_IPM_ONLY;
    else if (strcmp(mode_name, "gpdm-only") == 0)
        cfg.mode = CTL_MODE_GPDM_ONLY;
    else {
        fprintf(stderr, "stride bench synth: --mode %s: expected full, ipm-only or gpdm-only\n",
                mode_name);
        return 2;
    }

    char why[1024] = "";
    int rc = 1;
    gpdm_model *model = NULL;
    walk_script script = {0};
    ctl *c = NULL;
    double *us = NULL;
    terrain *terr = malloc(sizeof *terr);
    if (!terr)
        return 1;
    terrain_init_flat(terr);
    if (cfg.mode != CTL_MODE_IPM_ONLY || model_path) {
        const char *path = model_path ? model_path : "data/models/default.gpdm";
        if (modelio_load(path, &model, why, sizeof why) != 0) {
            fprintf(stderr, "stride bench synth: --model %s\n", why);
            goto done;
        }
        model_path = path;
    }
    if (script_path && walk_script_load(script_path, &script, why, sizeof why) != 0) {
        fprintf(stderr, "stride bench synth: %s\n", why);
        goto done;
    }
    int n = walk_frames(seconds, cfg.fps), warm = (int)ceil(cfg.fps);
    us = malloc((size_t)n * sizeof *us);
    st_error err = {0, ""};
    if (!us || ctl_create(model, terr, &cfg, &c, &err) != ST_OK) {
        fprintf(stderr, "stride bench synth: %s\n", us ? err.msg : "out of memory");
        goto done;
    }

    mat_blas_set_threads(1);
    int cpu = sched_getcpu();
    cpu_set_t set;
    CPU_ZERO(&set);
    int pinned = 0;
    if (cpu >= 0) {
        CPU_SET(cpu, &set);
        pinned = sched_setaffinity(0, sizeof set, &set) == 0;
    }

    uint64_t rs = cfg.seed;
    double heading = 0.0, next_turn = 2.0, loop_t0 = 0.0;
    int next = 0;
    double wall0 = stopwatch_now(), cpu_warm = stopwatch_thread_cpu();
    for (int k = 0; k < n; k++) {
        double now = k / cfg.fps;
        if (script_path) {
            if (now - loop_t0 >= script.end) { /* loop the script */
                ctl_reset(c);
                terrain_init_flat(terr);
                ctl_set_terrain(c, terr);
                loop_t0 = now;
                next = 0;
            }
            while (next < script.n && script.ev[next].t <= now - loop_t0 + 1e-9) {
                if (walk_apply(c, &script.ev[next], terr, why, sizeof why) != ST_OK) {
                    fprintf(stderr, "stride bench synth: %s:%d: entry %d: %s\n", script_path,
                            script.ev[next].line, next, why);
                    goto done;
                }
                next++;
            }
        } else if (now >= next_turn) {
            heading += (synth_rand(&rs) < 0.5 ? -1.0 : 1.0) * synth_rand(&rs) * 3.14159265358979;
            heading = atan2(sin(heading), cos(heading));
            ctl_set_heading(c, heading);
            next_turn = now + 2.0 + 4.0 * synth_rand(&rs);
        }
        if (k == warm) {
            cpu_warm = stopwatch_thread_cpu();
            wall0 = stopwatch_now();
        }
        ctl_frame f;
        double t0 = stopwatch_now();
        st_status st = ctl_step(c, &f);
        us[k] = 1e6 * (stopwatch_now() - t0);
        if (st != ST_OK) {
            fprintf(stderr, "stride bench synth: the controller failed at frame %d: %s\n", k,
                    st_status_name(st));
            goto done;
        }
    }
    double wall = stopwatch_now() - wall0, cpu_s = stopwatch_thread_cpu() - cpu_warm;
    /* What the two clock reads around each step cost by themselves (median of 1001). */
    double clk[1001];
    for (int i = 0; i < 1001; i++) {
        double a = stopwatch_now();
        clk[i] = 1e6 * (stopwatch_now() - a);
    }
    qsort(clk, 1001, sizeof *clk, cmp_double);
    int m = n - warm;
    double *v = us + warm, sum = 0.0;
    for (int i = 0; i < m; i++)
        sum += v[i];
    qsort(v, (size_t)m, sizeof *v, cmp_double);
    double mean = sum / m, p50 = v[(m - 1) / 2], p99 = v[(size_t)ceil(0.99 * m) - 1],
           max = v[m - 1];
    printf("bench synth: mode %s, model %s, %s; %d frames timed (%.0f s of walk at %g fps, "
           "first %d frames of warm-up not counted)\n",
           mode_name, model_path ? model_path : "none",
           script_path ? script_path : "random steering", m, m / cfg.fps, cfg.fps, warm);
    printf("  one session on CPU %d (%s), BLAS single-threaded\n", cpu,
           pinned ? "pinned" : "not pinned");
    printf("  us per frame: mean %.2f  p50 %.2f  p99 %.2f  max %.2f  (clock reads alone: %.3f)\n",
           mean, p50, p99, max, clk[500]);
    printf("  frames per second per core: %.0f (1 / mean); thread CPU %.3f s for %.3f s of "
           "stepping: %.0f frames per CPU second\n",
           1e6 / mean, cpu_s, wall, m / cpu_s);
    printf("  sessions per core at %g fps: %.0f\n", cfg.fps, 1e6 / mean / cfg.fps);
    rc = 0;
done:
    if (c)
        ctl_destroy(c);
    free(us);
    free(terr);
    walk_script_free(&script);
    gpdm_model_free(model);
    return rc;
}
