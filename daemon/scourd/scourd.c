/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* scourd: the scour monitoring daemon. Options and configuration; the logging is in
 * scourd-log.c, the loop in scourd-loop.c. See scourd(8) and daemon/README.md. */
#include "daemon/scourd/scourd.h"

#include <errno.h>
#include <getopt.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sysexits.h>

#include "drivers/drv_text.h"

static void usage(FILE *f)
{
    fprintf(f, "usage: scourd [-c FILE] [--interface IF] [--replay FILE|-] [--speed X]\n"
               "              [--state-dir DIR] [--exit-on-eof] [--drain-timeout S]\n"
               "       scourd --check-config FILE\n"
               "       scourd --config-template\n"
               "       scourd --version\n"
               "\n"
               "  -c, --config FILE     configuration (default /etc/scourd/scourd.conf)\n"
               "  --interface IF        CAN interface, overrides [can] interface\n"
               "  --replay FILE|-       read a candump log instead of the CAN bus\n"
               "  --speed X             replay pacing: 0 = as fast as possible (default),\n"
               "                        1 = real time, k = k times real time\n"
               "  --state-dir DIR       state directory, overrides [state] directory and\n"
               "                        $STATE_DIRECTORY\n"
               "  --exit-on-eof         at the end of a replay: finish, deliver, exit\n"
               "  --drain-timeout S     seconds to wait for the broker then (default 30)\n"
               "  --check-config FILE   validate FILE, print the effective config, exit\n"
               "  --config-template     print a config file with every key at its default and\n"
               "                        its documentation (the shipped scourd.conf), exit\n");
}

/* An option's number (drivers/drv_text.h's rules) in [0, 1e9]. */
static int parse_nonneg(const char *s, double *ret)
{
    double v;
    if (drv_text_double(s, &v) < 0 || !(v >= 0) || v > 1e9)
        return -EINVAL;
    *ret = v + 0.0; /* -0 -> 0 */
    return 0;
}

static int check_config(const char *path)
{
    struct scd_config cfg;
    char err[512];
    int r = scd_config_load(path, &cfg, err, sizeof(err));
    if (r < 0) {
        fprintf(stderr, "scourd: %s\n", err);
        return EX_CONFIG;
    }
    if (cfg.mqtt.password_file[0] && scourd_check_password_file(cfg.mqtt.password_file, true) < 0)
        return EX_CONFIG;
    if (scd_config_print(&cfg, stdout) < 0)
        return 1;
    return 0;
}

/* The signals the event loop handles (scourd-loop.c: signalfd sources), blocked as the very
 * first thing main does: one that arrives during the start-up (config, pipeline, state, broker
 * set-up) stays pending until the loop reads it, instead of taking its default action (SIGTERM:
 * exit 143 without a clean stop; SIGHUP: killed). Only the dynamic loader's work comes before
 * (about 10 ms for scourd's 25 libraries). The one-shot modes (--check-config,
 * --config-template) restore the mask scourd was started with. */
static sigset_t orig_mask;

static void block_signals(void)
{
    sigset_t ss;
    sigemptyset(&ss);
    sigaddset(&ss, SIGTERM);
    sigaddset(&ss, SIGINT);
    sigaddset(&ss, SIGHUP);
    sigprocmask(SIG_BLOCK, &ss, &orig_mask);
}

static void unblock_signals(void)
{
    sigprocmask(SIG_SETMASK, &orig_mask, NULL);
}

int main(int argc, char **argv)
{
    block_signals();
    enum {
        O_IFACE = 256,
        O_REPLAY,
        O_SPEED,
        O_STATE,
        O_EOF,
        O_DRAIN,
        O_CHECK,
        O_TEMPLATE,
        O_VERSION
    };
    static const struct option lo[] = {
        {"config", required_argument, NULL, 'c'},
        {"interface", required_argument, NULL, O_IFACE},
        {"replay", required_argument, NULL, O_REPLAY},
        {"speed", required_argument, NULL, O_SPEED},
        {"state-dir", required_argument, NULL, O_STATE},
        {"exit-on-eof", no_argument, NULL, O_EOF},
        {"drain-timeout", required_argument, NULL, O_DRAIN},
        {"check-config", required_argument, NULL, O_CHECK},
        {"config-template", no_argument, NULL, O_TEMPLATE},
        {"version", no_argument, NULL, O_VERSION},
        {"help", no_argument, NULL, 'h'},
        {NULL, 0, NULL, 0},
    };
    struct scourd_opts o = {
        .config_path = "/etc/scourd/scourd.conf",
        .drain_timeout_s = 30,
    };
    int c;
    opterr = 0; /* our message, as scour-analyze and bridge-sim */
    while ((c = getopt_long(argc, argv, "c:h", lo, NULL)) != -1) {
        switch (c) {
        case 'c':
            o.config_path = optarg;
            break;
        case O_IFACE:
            o.interface = optarg;
            break;
        case O_REPLAY:
            o.replay = optarg;
            break;
        case O_SPEED:
            if (parse_nonneg(optarg, &o.speed) < 0) {
                fprintf(stderr, "scourd: --speed: '%s' is not a number >= 0\n", optarg);
                return EX_USAGE;
            }
            break;
        case O_STATE:
            o.state_dir = optarg;
            break;
        case O_EOF:
            o.exit_on_eof = true;
            break;
        case O_DRAIN:
            if (parse_nonneg(optarg, &o.drain_timeout_s) < 0) {
                fprintf(stderr, "scourd: --drain-timeout: '%s' is not a number >= 0\n", optarg);
                return EX_USAGE;
            }
            break;
        case O_CHECK:
            unblock_signals();
            return check_config(optarg);
        case O_TEMPLATE:
            unblock_signals();
            return scd_config_write_template(stdout) < 0 || fflush(stdout) != 0 ? 1 : 0;
        case O_VERSION:
            printf("scourd %s (CAN protocol v1)\n", SCOURD_VERSION);
            return 0;
        case 'h':
            usage(stdout);
            return 0;
        default:
            fprintf(stderr, "scourd: unknown or incomplete option '%s'\n", argv[optind - 1]);
            usage(stderr);
            return EX_USAGE;
        }
    }
    if (optind < argc) {
        fprintf(stderr, "scourd: unexpected argument '%s'\n", argv[optind]);
        usage(stderr);
        return EX_USAGE;
    }
    if (o.state_dir && (!*o.state_dir || strlen(o.state_dir) >= SCD_CONFIG_PATH_MAX)) {
        fprintf(stderr, "scourd: --state-dir: the path must be 1 to %d characters\n",
                SCD_CONFIG_PATH_MAX - 1);
        return EX_USAGE;
    }
    static struct scd_config cfg;
    char err[512];
    int r = scd_config_load(o.config_path, &cfg, err, sizeof(err));
    if (r < 0) {
        scourd_log(LOG_ERR, "%s", err);
        return EX_CONFIG;
    }
    static struct scd_config file_cfg;
    file_cfg = cfg;
    o.file_cfg = &file_cfg;
    scourd_set_log_level((int)cfg.log.level);
    if (o.interface) {
        if (strlen(o.interface) >= sizeof(cfg.can.interface) || !*o.interface) {
            scourd_log(LOG_ERR, "--interface: '%s' is not a valid interface name", o.interface);
            return EX_USAGE;
        }
        snprintf(cfg.can.interface, sizeof(cfg.can.interface), "%s", o.interface);
    }
    return scourd_run(&o, &cfg);
}
