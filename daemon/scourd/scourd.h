/* scourd: the program's own parts (not in libscd.a): command line, logging and the event loop.
 * scourd.c holds main, options and logging; scourd-loop.c the sd-event loop that ties the input
 * driver, the pipeline, the MQTT publisher and the state directory together. */
#ifndef SCOURD_H
#define SCOURD_H

#include <stdbool.h>
#include <syslog.h>

#include "daemon/lib/scd_config.h"

#define SCOURD_VERSION "0.1.0"

struct scourd_opts {
    const char *config_path; /* -c FILE */
    const char *interface;   /* --interface IF: overrides [can] interface */
    const char *replay;      /* --replay FILE|-: candump log instead of SocketCAN */
    double speed;            /* --speed X: replay pacing, 0 = as fast as possible */
    const char *state_dir;   /* --state-dir DIR: overrides [state] directory (and
                                $STATE_DIRECTORY from systemd) */
    bool exit_on_eof;        /* --exit-on-eof: at the end of a replay, deliver and stop */
    double drain_timeout_s;  /* --drain-timeout S: how long to wait for the broker then */
};

/* Log to stderr with a "<N>" syslog priority prefix (the journal reads it). Messages above the
 * configured level are dropped. */
void scourd_log(int prio, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
void scourd_set_log_level(int prio);

/* The state directory, chosen once at start (scourd-state.c; scourd(8) "STATE DIRECTORY"):
 *   --state-dir DIR     created (mode 0700, parent must exist) if missing: asked for explicitly;
 *   $STATE_DIRECTORY    systemd's StateDirectory= (the first of its ':'-separated paths);
 *   [state] directory   only if it exists; a replay does not use the service's (the default
 *                       /var/lib/scourd or below it);
 *   otherwise a replay keeps its state in a private temporary directory, removed by
 *   scourd_statedir_done, and live input is refused with -ENOENT (exit EX_CONFIG).
 * Logs why on failure; returns 0 or a negative errno. */
struct scourd_statedir {
    char path[SCD_CONFIG_PATH_MAX];
    const char *source; /* "--state-dir", "$STATE_DIRECTORY", "[state] directory", "temporary" */
    bool temporary;     /* made by scourd_statedir_pick: removed with its files at exit */
};
int scourd_statedir_pick(const struct scourd_opts *o, const struct scd_config *cfg,
                         struct scourd_statedir *ret);
void scourd_statedir_done(struct scourd_statedir *sd);

/* Runs the daemon until SIGTERM/SIGINT (or the end of a replay with exit_on_eof). Returns the
 * process exit status. */
int scourd_run(const struct scourd_opts *o, struct scd_config *cfg);

#endif
