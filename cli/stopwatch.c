/* stopwatch.c - clock_gettime wrappers (see stopwatch.h). */
#define _POSIX_C_SOURCE 200809L
#include "stopwatch.h"

#include <time.h>

static double stopwatch_read(clockid_t id)
{
    struct timespec t;
    clock_gettime(id, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

double stopwatch_now(void)
{
    return stopwatch_read(CLOCK_MONOTONIC);
}

double stopwatch_thread_cpu(void)
{
    return stopwatch_read(CLOCK_THREAD_CPUTIME_ID);
}

double stopwatch_process_cpu(void)
{
    return stopwatch_read(CLOCK_PROCESS_CPUTIME_ID);
}
