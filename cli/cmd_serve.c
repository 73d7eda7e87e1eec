/* cmd_serve.c - `stride serve`: placeholder until its issue lands; says so and fails. */
#include <stdio.h>

#include "commands.h"

int cmd_serve(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    fprintf(stderr, "stride serve: not built yet in this version\n");
    return 1;
}
