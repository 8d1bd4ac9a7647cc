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

#endif
