/* STAND-IN: delete this file when core/terrain.c lands in main (branch controller owns it).
 *
 * standin_terrain.c - a minimal implementation of core/terrain.h so that the server can map
 * `terrain` messages onto the terrain value before the real module is merged: validation of
 * the documented ranges, and height queries over stairs and boxes.
 */
#if defined(__has_include)
#if __has_include("../core/terrain.c")
#error "core/terrain.c exists now: delete server/standin_terrain.c"
#endif
#endif

#include <math.h>

#include "terrain.h"

void terrain_init_flat(terrain *t)
{
    t->count = 0;
}

static int in_range(double v, double lo, double hi)
{
    return isfinite(v) && v >= lo && v <= hi;
}

st_status terrain_add(terrain *t, const terrain_feature *f, st_error *err)
{
    if (t->count >= TERRAIN_MAX_FEATURES)
        return st_fail(err, ST_ERANGE, 0, "terrain: more than %d features", TERRAIN_MAX_FEATURES);
    if (f->kind == TERRAIN_STAIRS) {
        const terrain_stairs *s = &f->u.stairs;
        if (!isfinite(s->x) || !isfinite(s->z) || !isfinite(s->heading))
            return st_fail(err, ST_EINVAL, 0, "stairs: position and heading must be finite");
        if (!in_range(s->rise, 0.05, 0.30))
            return st_fail(err, ST_ERANGE, 0, "stairs: rise outside 0.05..0.30");
        if (!in_range(s->run, 0.15, 0.60))
            return st_fail(err, ST_ERANGE, 0, "stairs: run outside 0.15..0.60");
        if (!in_range(s->width, 0.3, 10.0))
            return st_fail(err, ST_ERANGE, 0, "stairs: width outside 0.3..10");
        if (s->count < 1 || s->count > TERRAIN_MAX_STEPS)
            return st_fail(err, ST_ERANGE, 0, "stairs: count outside 1..%d", TERRAIN_MAX_STEPS);
        if (!in_range(s->landing, 0.0, 20.0))
            return st_fail(err, ST_ERANGE, 0, "stairs: landing outside 0..20");
    } else if (f->kind == TERRAIN_BOX) {
        const terrain_box *b = &f->u.box;
        if (!isfinite(b->x) || !isfinite(b->z) || !isfinite(b->heading))
            return st_fail(err, ST_EINVAL, 0, "box: position and heading must be finite");
        if (!in_range(b->sx, 0.05, 20.0) || !in_range(b->sz, 0.05, 20.0))
            return st_fail(err, ST_ERANGE, 0, "box: size outside 0.05..20");
        if (!in_range(b->height, 0.01, 2.0))
            return st_fail(err, ST_ERANGE, 0, "box: height outside 0.01..2");
    } else {
        return st_fail(err, ST_EINVAL, 0, "terrain: unknown feature kind %d", (int)f->kind);
    }
    t->features[t->count++] = *f;
    return ST_OK;
}

/* (x, z) in a feature's frame: u along its heading, v to its side. */
static void local_uv(double x, double z, double ox, double oz, double heading, double *u, double *v)
{
    double dx = x - ox, dz = z - oz, s = sin(heading), c = cos(heading);
    *u = dx * s + dz * c;
    *v = dx * c - dz * s;
}

static double stairs_height(const terrain_stairs *s, double x, double z)
{
    double u, v;
    local_uv(x, z, s->x, s->z, s->heading, &u, &v);
    if (fabs(v) > 0.5 * s->width)
        return 0.0;
    double flight = s->count * s->run;
    double top = s->count * s->rise;
    if (!s->down) {
        if (u < 0.0)
            return 0.0;
        if (u < flight)
            return (floor(u / s->run) + 1.0) * s->rise;
        return u < flight + s->landing ? top : 0.0;
    }
    if (u < -s->landing)
        return 0.0;
    if (u < 0.0)
        return top;
    if (u < flight)
        return (s->count - 1 - floor(u / s->run)) * s->rise;
    return 0.0;
}

static double box_height(const terrain_box *b, double x, double z)
{
    double u, v;
    local_uv(x, z, b->x, b->z, b->heading, &u, &v);
    return (fabs(v) <= 0.5 * b->sx && fabs(u) <= 0.5 * b->sz) ? b->height : 0.0;
}

double terrain_height(const terrain *t, double x, double z)
{
    double h = 0.0;
    for (int i = 0; t && i < t->count; i++) {
        const terrain_feature *f = &t->features[i];
        double fh = f->kind == TERRAIN_STAIRS ? stairs_height(&f->u.stairs, x, z)
                                              : box_height(&f->u.box, x, z);
        if (fh > h)
            h = fh;
    }
    return h;
}
