/* cmd_metrics.c - `stride metrics`: placeholder until its issue lands; says so and fails. */
#include <stdio.h>

#include "commands.h"

int cmd_metrics(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    fprintf(stderr, "stride metrics: not built yet in this version\n");
    return 1;
}
