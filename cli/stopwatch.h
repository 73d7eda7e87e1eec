/* stopwatch.h - the clocks the commands measure with (seconds, as doubles). */
#ifndef CLI_STOPWATCH_H
#define CLI_STOPWATCH_H

/* CLOCK_MONOTONIC wall time. */
double stopwatch_now(void);
/* CPU time of the calling thread: counts work done, not time spent waiting for a core. */
double stopwatch_thread_cpu(void);
/* CPU time of the whole process. */
double stopwatch_process_cpu(void);

#endif
