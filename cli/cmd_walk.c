/* cmd_walk.c - `stride walk`: placeholder until its issue lands; says so and fails. */
#include <stdio.h>

#include "commands.h"

int cmd_walk(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    fprintf(stderr, "stride walk: not built yet in this version\n");
    return 1;
}
