/* cmd_bench.c - `stride bench`: placeholder until its issue lands; says so and fails. */
#include <stdio.h>

#include "commands.h"

int cmd_bench(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    fprintf(stderr, "stride bench: not built yet in this version\n");
    return 1;
}
