/* bench_synth.h - `stride bench synth`: microseconds per output frame of one controller
 * session on one core. */
#ifndef CLI_BENCH_SYNTH_H
#define CLI_BENCH_SYNTH_H

/* argv[0] is "synth". Returns the exit status. */
int bench_synth(int argc, char **argv);

#endif
