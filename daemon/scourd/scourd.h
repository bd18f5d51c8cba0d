/* scourd: the program's own parts (not in libscd.a): command line, logging and the event loop.
 * scourd.c holds main, options and logging; scourd-loop.c the sd-event loop that ties the input
 * driver, the pipeline, the MQTT publisher and the state directory together. */
#ifndef SCOURD_H
#define SCOURD_H

#include <stdbool.h>
#include <syslog.h>

#include "daemon/lib/scd_config.h"
#include "drivers/drv_version.h"

/* one version for every program: drivers/drv_version.h */
#define SCOURD_VERSION SCOURWATCH_VERSION

struct scourd_opts {
    const char *config_path;           /* -c FILE */
    const char *interface;             /* --interface IF: overrides [can] interface */
    const char *replay;                /* --replay FILE|-: candump log instead of SocketCAN */
    double speed;                      /* --speed X: replay pacing, 0 = as fast as possible */
    const char *state_dir;             /* --state-dir DIR: overrides [state] directory (and
                                          $STATE_DIRECTORY from systemd) */
    bool exit_on_eof;                  /* --exit-on-eof: at the end of a replay, deliver and stop */
    double drain_timeout_s;            /* --drain-timeout S: how long to wait for the broker then */
    const struct scd_config *file_cfg; /* the config as the file said at start, before the
                                          command line's overrides (what SIGHUP compares) */
};

/* Log to stderr with a "<N>" syslog priority prefix (the journal reads it). Messages above the
 * configured level are dropped. */
void scourd_log(int prio, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
void scourd_set_log_level(int prio);

/* Runs the daemon until SIGTERM/SIGINT (or the end of a replay with exit_on_eof). Returns the
 * process exit status. */
int scourd_run(const struct scourd_opts *o, struct scd_config *cfg);

#endif
