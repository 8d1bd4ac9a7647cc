/* tubetree: the command line.  Uses only the public API (curl's rule). */
#include "commands.h"
#include "tubetree/modules.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Add a command: declare it here, add a row to the table. */

static const tt_command commands[] = {
    {"demo", cmd_demo, "the main job on the embedded default input (README)"},
    {"run", cmd_run, "CT study -> surface, centerlines, DICOM surface, report, preview"},
    {"extract", cmd_extract, "CT study -> centerline tree (SWC)"},
    {"phantom", cmd_phantom, "write a CTA-like DICOM phantom of a known vessel tree"},
    {"prepare", cmd_prepare, "centerlines -> prepared centerlines"},
    {"mesh", cmd_mesh, "centerlines -> surface or base mesh (OBJ, PLY, VTP, STL, ...)"},
    {"check", cmd_check, "check a mesh: 2-manifold, orientation, self-intersections (JSON)"},
    {NULL, NULL, NULL},
};

static void usage(FILE *f)
{
    fprintf(f, "tubetree %s: CT angiography to vessel surface models\n\nusage: tubetree COMMAND [options]\n\ncommands:\n",
            TT_VERSION_STRING);
    for (const tt_command *c = commands; c->name; c++)
        fprintf(f, "  %-10s %s\n", c->name, c->summary);
    fprintf(f, "\n`tubetree COMMAND --help` describes a command's options.\n"
               "`tubetree --xml` prints the 3D Slicer CLI module description.\n\n"
               "exit status: the tt_status code: 0 ok, 1 usage, 2 i/o, 3 parse, 4 invalid,\n"
               "5 topology, 6 no memory, 7 limit, 8 unsupported, 9 not found, 10 mesh check,\n"
               "11 output exists, 12 internal, 13 cancelled (`tubetree check`: 1 = not an\n"
               "oriented 2-manifold)\n");
}

/* The third-party readers (ITK/GDCM, VTK) run in a child process: a file
 * that crashes or hangs one ends with exit 3 and a message naming it
 * (README, "Damaged files").  TUBETREE_IN_PROCESS=1 reads in this process
 * (debuggers); TUBETREE_READ_TIMEOUT sets the time limit of one read. */
static void isolate_readers(void)
{
    tt_isolation iso = {1, 900.0, 0};
    const char *in = getenv("TUBETREE_IN_PROCESS"), *limit = getenv("TUBETREE_READ_TIMEOUT");
    if (in && *in && strcmp(in, "0") != 0)
        iso.enabled = 0;
    if (limit && *limit) {
        char *end;
        double s = strtod(limit, &end);
        if (*end == 0 && s >= 0)
            iso.seconds = s;
    }
    tt_isolation_set(&iso);
}

int main(int argc, char **argv)
{
    isolate_readers();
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
    if (!strcmp(argv[1], "--xml"))
        return cmd_xml(argc - 1, argv + 1);
    if (argv[1][0] == '-' && argv[1][1] == '-') /* 3D Slicer runs the CLI module so */
        return cmd_slicer(argc, argv);
    for (const tt_command *c = commands; c->name; c++)
        if (!strcmp(argv[1], c->name))
            return c->run(argc - 1, argv + 1);
    fprintf(stderr, "tubetree: unknown command '%s'\n", argv[1]);
    usage(stderr);
    return TT_ERR_USAGE;
}
