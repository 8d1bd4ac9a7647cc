/* The subcommands of `tubetree`: one file apps/cmd_<name>.c each, one line in
 * the table in tubetree.c.  Each returns the process exit code (a tt_status
 * value: 0 ok, see README for the rest). */
#ifndef TT_APPS_COMMANDS_H
#define TT_APPS_COMMANDS_H

typedef int (*tt_command_fn)(int argc, char **argv);

typedef struct tt_command {
    const char *name;
    tt_command_fn run;
    const char *summary;
} tt_command;

int cmd_mesh(int argc, char **argv);
int cmd_check(int argc, char **argv);
int cmd_prepare(int argc, char **argv);
int cmd_extract(int argc, char **argv);
int cmd_run(int argc, char **argv);
int cmd_phantom(int argc, char **argv);
int cmd_demo(int argc, char **argv);
int cmd_xml(int argc, char **argv);    /* tubetree --xml (3D Slicer) */
int cmd_slicer(int argc, char **argv); /* tubetree --flag ... VOLUME, as Slicer calls it */

#endif
