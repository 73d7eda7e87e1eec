/* cmd_train.c - `stride train`: placeholder until its issue lands; says so and fails. */
#include <stdio.h>

#include "commands.h"

int cmd_train(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    fprintf(stderr, "stride train: not built yet in this version\n");
    return 1;
}
