/* tubetree: the command line.  Uses only the public API (curl's rule). */
#include "commands.h"
#include "tubetree/modules.h"

#include <stdio.h>
#include <string.h>

/* Add a command: declare it here, add a row to the table. */

static const tt_command commands[] = {
    {NULL, NULL, NULL},
};

static void usage(FILE *f)
{
    fprintf(f, "tubetree %s: CT angiography to vessel surface models\n\nusage: tubetree COMMAND [options]\n\ncommands:\n",
            TT_VERSION_STRING);
    for (const tt_command *c = commands; c->name; c++)
        fprintf(f, "  %-10s %s\n", c->name, c->summary);
    fprintf(f, "\n`tubetree COMMAND --help` describes a command's options.\n");
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        usage(stderr);
        return TT_ERR_USAGE;
    }
    if (!strcmp(argv[1], "--help") || !strcmp(argv[1], "-h") || !strcmp(argv[1], "help")) {
        usage(stdout);
        return 0;
    }
    if (!strcmp(argv[1], "--version")) {
        printf("tubetree %s\n", TT_VERSION_STRING);
        return 0;
    }
    for (const tt_command *c = commands; c->name; c++)
        if (!strcmp(argv[1], c->name))
            return c->run(argc - 1, argv + 1);
    fprintf(stderr, "tubetree: unknown command '%s'\n", argv[1]);
    usage(stderr);
    return TT_ERR_USAGE;
}
