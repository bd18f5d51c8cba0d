/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* scd_config: the daemon's configuration (INI, parsed with inih).
 *
 * One struct holds every key of scourd and scour-analyze. scd_config_defaults() fills it with the
 * shipped defaults (etc/scourd.conf parses to exactly these); scd_config_load() and
 * scd_config_parse_string() start from the defaults and apply a file; scd_config_print() writes
 * the effective config in the same INI format, so that print -> parse -> print is the identity.
 *
 * Units are SI; every field's unit, range and default is stated beside it (ranges are checked by
 * the parser and by scd_config_validate()). Defaults marked [study] were chosen by the
 * detection study (issue 8, tests/bench/DETECTION.md).
 *
 * Errors: functions return 0 or a negative errno (-EINVAL for bad content, -errno of the failing
 * call for I/O). The message written to err has one fixed format:
 *     <file>:<line>: [<section>] <key>: <what is wrong>
 * e.g. "scourd.conf:12: [analysis] band_high_hz: value 80 out of range (band_low_hz < x <
 * sample_rate_hz/2 = 50)". When no line applies (a cross-field check on defaults, or
 * scd_config_validate() on a struct) the ":<line>" part is left out; syntax errors that belong to
 * no key leave out the "[<section>] <key>: " part. ret_cfg is untouched on failure.
 *
 * File syntax (inih, as configured by Debian's libinih): "[section]" headers, "key = value"
 * lines, comments on their own line starting with ';' or '#', inline comments after " ;".
 * Leading whitespace is ignored (no continuation lines). Lines are at most
 * SCD_CONFIG_LINE_MAX characters. Unknown sections and keys, duplicate keys (except
 * [calibration] point), keys outside a section and lines without '=' are errors. Numbers are
 * decimal in the C locale, the whole value consumed, finite (no nan/inf, no hex floats); CAN IDs
 * may also be written 0x... . Booleans: true/false/yes/no/1/0. Strings: no control characters,
 * no leading ';' and no " ;" (both would read as comments). There is no inline password key:
 * the MQTT password is read from [mqtt] password_file.
 */
#ifndef SCD_CONFIG_H
#define SCD_CONFIG_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#define SCD_CONFIG_NSENSORS   3       /* S1 (mid-left span, vertical), S2 (pier top), S3 */
#define SCD_CONFIG_LINE_MAX   190     /* characters per line, without the newline */
#define SCD_CONFIG_IFNAME_MAX 16      /* buffer, IFNAMSIZ: at most 15 characters */
#define SCD_CONFIG_NAME_MAX   32      /* buffer: sensor names, at most 31 characters */
#define SCD_CONFIG_ID_MAX     64      /* buffer: bridge_id, client_id, username: 63 characters */
#define SCD_CONFIG_PATH_MAX   128     /* buffer: paths, host, base topic: 127 characters */
#define SCD_CONFIG_CAL_MAX    64      /* calibration points at most */
#define SCD_CONFIG_FILE_MAX   1048576 /* bytes: larger config files are refused */

enum scd_cfg_window {
    SCD_CFG_WINDOW_HANN,
    SCD_CFG_WINDOW_HAMMING,
    SCD_CFG_WINDOW_RECT,
};

enum scd_cfg_msr {
    SCD_CFG_MSR_SVD,      /* MSR = u1(S1)/u1(S2), first singular vector of G(f) at the peak */
    SCD_CFG_MSR_CROSS,    /* noise-robust: from the cross-spectrum G12/G22 around the peak */
    SCD_CFG_MSR_CROSSREF, /* G13/G23 around the peak: S3 as the reference channel */
};

/* [analysis] msr_nodes: the MSR the decision engine tests */
enum scd_cfg_msr_nodes {
    SCD_CFG_MSR_NODES_S1,   /* S1/S2 (the paper's) */
    SCD_CFG_MSR_NODES_S1S3, /* sign(S1/S2) sqrt(|S1/S2| |S3/S2|): both mid-spans */
};

enum scd_cfg_test {
    SCD_CFG_TEST_KSIGMA, /* the paper's rule: |change| > k standard deviations */
    SCD_CFG_TEST_TTEST,  /* two-sample (Welch) t-test at level alpha */
};

/* [compensation] mode (values as enum scd_envcomp_mode). */
enum scd_cfg_comp_mode {
    SCD_CFG_COMP_OFF = 0,
    SCD_CFG_COMP_COVARIATES = 1,
    SCD_CFG_COMP_OUTPUT_ONLY = 2,
    SCD_CFG_COMP_AUTO = 3,
};

/* [mqtt] commands: when scourd acts on the commands it receives (scourd(8), COMMANDS). */
enum scd_cfg_commands {
    SCD_CFG_COMMANDS_AUTHENTICATED, /* only with username, password_file and tls set: a broker
                                       that authenticates its clients, whose ACL decides who
                                       may write cmd/# */
    SCD_CFG_COMMANDS_ALWAYS,        /* whatever the connection (the broker's ACL alone) */
    SCD_CFG_COMMANDS_NEVER,         /* none (each is counted as rejected) */
};

/* Values are syslog priorities (LOG_ERR ... LOG_DEBUG), for "<N>" journal prefixes. */
enum scd_cfg_log_level {
    SCD_CFG_LOG_ERR = 3,
    SCD_CFG_LOG_WARNING = 4,
    SCD_CFG_LOG_NOTICE = 5,
    SCD_CFG_LOG_INFO = 6,
    SCD_CFG_LOG_DEBUG = 7,
};

struct scd_config_sensor {
    char name[SCD_CONFIG_NAME_MAX]; /* label in messages; default "S1", "S2", "S3"; 1..31 chars */
    double scale;                   /* m/s^2 per LSB; 1e-12 <= x <= 1; default 1e-5 */
    int sign;                       /* orientation: +1 or -1, multiplies samples; default +1 */
};

struct scd_config_cal_point {
    double depth_m; /* scour depth at the pier, m; first point 0, strictly increasing, <= 100 */
    double msr;     /* MSR = phi1(S1)/phi1(S2) at that depth; nonzero, |x| <= 1000 */
    double f_hz;    /* first natural frequency at that depth, Hz; 0 < x <= 1000 */
    /* Optional band (bridge-sim calibrate --bridge FITTED): standard deviations of the relative
       changes msr/msr_0 - 1 and f/f_0 - 1 at that depth from the model fit; 0 <= x <= 1; every
       point has them or none does (calibration.band) */
    double sd_rel_msr;
    double sd_rel_f;
};

struct scd_config {
    struct {
        char interface[SCD_CONFIG_IFNAME_MAX]; /* default "can0"; 1..15 chars */
        bool fd;                               /* CAN FD frames; default false */
        unsigned node[SCD_CONFIG_NSENSORS];    /* node numbers of S1..S3; 1..127, distinct;
                                                  default 1, 2, 3 */
        uint32_t sample_base_id;               /* sample frames at ID base + node; 11-bit;
                                                  default 0x180 */
        uint32_t status_base_id;               /* status frames at ID base + node; 11-bit;
                                                  default 0x280; ID sets must not overlap */
        uint32_t rcvbuf_bytes;  /* SO_RCVBUF request, bytes; 4096..268435456; default 2097152 */
        unsigned rx_batch;      /* frames per recvmmsg call; 1..1024; default 64 */
        double node_timeout_s;  /* a node silent this long is reported lost; 0.1..3600; def. 5 */
        double stall_timeout_s; /* no sample at all this long: the bus is reported silent;
                                   1..86400; default 60 */
        double reopen_s;        /* retry interval after the interface goes away; 0.1..3600;
                                   default 1 */
    } can;
    struct scd_config_sensor sensors[SCD_CONFIG_NSENSORS]; /* [sensors] s1_*, s2_*, s3_* */
    struct {
        double sample_rate_hz;        /* node sample rate fs, Hz; 1..100000; default 100 */
        double segment_s;             /* segment length, s; 1..86400; default 100; a whole
                                         number of samples, divisible by decimation */
        unsigned segments_per_window; /* 1..1000; default 10 (window = 1000 s) */
        double band_low_hz;           /* mode-1 search band, Hz; 0 < low < high; default 0.8 */
        double band_high_hz;          /* < fs / decimation / 2; default 3.0 */
        unsigned welch_nperseg;       /* Welch segment length, samples (after decimation);
                                         16..segment samples; default 2048 */
        double welch_overlap;         /* fraction of nperseg; 0 <= x <= 0.95; default 0.5:
                                         noverlap = floor(overlap * nperseg) */
        unsigned welch_nfft;          /* FFT length (zero padding); even, nperseg..1048576; 8192 */
        enum scd_cfg_window window;   /* welch_window; default hann */
        bool welch_detrend;           /* subtract each Welch block's mean; default true */
        unsigned decimation;          /* 1 = off; 1..64; default 1 (anti-alias filter in dsp) */
        enum scd_cfg_msr msr_estimator;   /* default cross (noise-robust; the detection study,
                                             tests/bench/DETECTION.md) */
        enum scd_cfg_msr_nodes msr_nodes; /* default s1 */
        unsigned max_gap_interp_samples;  /* longest gap interpolated, samples; 0 = never;
                                             0..1000; default 4 (the loss study) */
        double min_valid_fraction;        /* a segment with fewer valid (received or interpolated)
                                             samples is not analysed; 0 < x <= 1; default 0.5 */
        unsigned late_horizon_samples;    /* a frame overtaken by later ones is still placed
                                             when at most this far behind, samples; 0..1000;
                                             default 200 */
    } analysis;
    struct {
        unsigned baseline_windows;    /* B: windows pooled into the commissioning baseline;
                                         1..1000; default 5 [study] */
        unsigned current_windows;     /* latest windows pooled and tested together; 1..16;
                                         default 2 [study] */
        enum scd_cfg_test test;       /* significance test; default ttest [study] */
        double k;                     /* ksigma: threshold in standard errors of the difference
                                         of the means (scd_decision.h); 0 < x <= 100;
                                         default 2.576 [study] */
        double alpha;                 /* ttest: two-sided significance level; 0 < x <= 0.5;
                                         default 0.01 [study] */
        double min_rel_change_f;      /* minimum |df/f| to count, fraction; 0 <= x < 1;
                                         default 0.005 [study] */
        double min_rel_change_msr;    /* minimum |dMSR/MSR|, fraction; 0 <= x < 1;
                                         default 0.015 [study] */
        unsigned raise_windows;       /* N: agreeing windows to raise an alert; 1..1000;
                                         default 2 [study] */
        unsigned clear_windows;       /* M: windows without it to clear; 1..1000; default 3
                                         [study] */
        unsigned min_window_segments; /* valid segments a window needs for a verdict;
                                         2..segments_per_window; default 6 [study] */
        /* N_w: raise_windows for the warning-severity alerts (indeterminate, refilling);
         * 1..1000; default 3 [study] */
        unsigned raise_windows_warning;
    } decision;
    struct {
        enum scd_cfg_comp_mode mode; /* default auto [study] (scd_decision.h "Compensation") */
        double training_h;           /* training commissioning, h; 1..500; 48 [study] */
        double tau_fast_h, tau_mid_h, tau_slow_h; /* filter time constants, h; 0..240; 0, 3, 12 */
        unsigned min_windows_per_param;           /* overfitting guard; 1..100; default 5 */
        double min_span_c;                        /* degC; 0..50; default 3 */
        double ridge;                  /* fraction of the windows; 0..10; default 0.01 [study] */
        double range_margin_c;         /* degC; 0..20; default 2 [study] */
        double range_margin_rel;       /* fraction; 0..0.5; default 0.01 [study] */
        double temp_min_c, temp_max_c; /* degC; -100..100; default -50, 80 */
        unsigned stuck_windows;        /* 2..10000; default 22 */
        double stuck_tol_c;            /* degC; 0..1; default 0.005 */
        double max_leverage_ratio;     /* joint range; 0..1e6; default 3 [study] */
        double daily_mean_h;           /* daily-mean range check, h; 0..100; 24 [study] */
        double learning_h;             /* learning after the first fit, h; 0..2000; 336 */
        bool learn_new_weather;        /* after it, learn windows outside the range; true */
        double refit_h;                /* at most one refit per, h; 0.1..2000; 24 */
        double f2_band_low_hz, f2_band_high_hz; /* second FDD band (f2), Hz; default 4.6, 6.6 */
        double f3_band_low_hz, f3_band_high_hz; /* third (f3), Hz; default 6.6, 9.0 */
    } compensation;
    struct {
        size_t n;  /* 0 (no depth estimate) or 2..SCD_CONFIG_CAL_MAX; default 0 */
        bool band; /* the points carry sd_rel_msr, sd_rel_f (5 values each) */
        struct scd_config_cal_point point[SCD_CONFIG_CAL_MAX]; /* [calibration] point lines,
                                                                  written by bridge-sim */
    } calibration;
    struct {
        char host[SCD_CONFIG_PATH_MAX];          /* broker host name or address; default
                                                    "localhost" */
        unsigned port;                           /* 1..65535; default 1883 */
        char bridge_id[SCD_CONFIG_ID_MAX];       /* [A-Za-z0-9_-], 1..56 chars; default "bridge1" */
        char base_topic[SCD_CONFIG_PATH_MAX];    /* empty in the file = "scourwatch/<bridge_id>";
                                                    always the effective topic here; no '+', '#',
                                                    no leading or trailing '/' */
        char client_id[SCD_CONFIG_ID_MAX];       /* empty in the file = "scourd-<bridge_id>";
                                                    always the effective id here (fixed, for the
                                                    persistent session) */
        unsigned keepalive_s;                    /* 5..3600; default 60 */
        unsigned qos;                            /* 0..2; default 1 */
        char username[SCD_CONFIG_ID_MAX];        /* empty = none; default empty */
        char password_file[SCD_CONFIG_PATH_MAX]; /* file holding the password (first line);
                                                    needs username; default empty */
        bool tls;                                /* default false */
        char tls_ca_file[SCD_CONFIG_PATH_MAX];   /* required when tls; default empty */
        char tls_cert_file[SCD_CONFIG_PATH_MAX]; /* client certificate; with tls_key_file */
        char tls_key_file[SCD_CONFIG_PATH_MAX];  /* client key; with tls_cert_file */
        unsigned reconnect_min_s;                /* backoff start, s; 1..3600; default 1 */
        unsigned reconnect_max_s;                /* backoff cap, s; min..3600; default 60 */
        unsigned health_interval_s;              /* health publication period, s; 1..86400;
                                                    default 60 */
        enum scd_cfg_commands commands;          /* authenticated|always|never; default
                                                    authenticated */
        char ha_discovery_prefix[SCD_CONFIG_PATH_MAX]; /* Home Assistant discovery topic
                                                          prefix; empty = off (default) */
    } mqtt;
    struct {
        char directory[SCD_CONFIG_PATH_MAX]; /* default "/var/lib/scourd" */
        unsigned history_max;                /* window history lines kept; 1..10000000;
                                                default 100000 (about 3 years) */
        uint64_t outbox_max_bytes;           /* outbox size cap, bytes; 4096..1073741824;
                                                default 16777216 */
        uint64_t pending_max_bytes;          /* results waiting in memory for the disk, bytes
                                                (outbox and history each); 4096..1073741824;
                                                default 1048576 */
    } state;
    struct {
        enum scd_cfg_log_level level; /* err|warning|notice|info|debug; default info */
    } log;
};

/* Fills cfg with the defaults (every byte written, so memcmp of two defaults is 0). */
void scd_config_defaults(struct scd_config *cfg);

/* Reads and parses the file at path (at most SCD_CONFIG_FILE_MAX bytes) on top of the
 * defaults, then validates. Messages name path as given. -EINVAL bad content, -EFBIG too
 * large, -errno of open/read otherwise. */
int scd_config_load(const char *path, struct scd_config *ret_cfg, char *err, size_t errlen);

/* The same on a NUL-terminated text; name stands for the file in messages. */
int scd_config_parse_string(const char *text, const char *name, struct scd_config *ret_cfg,
                            char *err, size_t errlen);

/* Checks every field's range and the cross-field constraints (band within Nyquist, nfft >=
 * nperseg, nperseg <= segment samples, distinct node IDs, TLS files, ...). Messages have no file
 * or line: "[analysis] band_high_hz: ...". 0 or -EINVAL. */
int scd_config_validate(const struct scd_config *cfg, char *err, size_t errlen);

/* Writes the effective config as INI (sections in a fixed order, every key, numbers in the C
 * locale with the shortest text that reads back to the same double). 0 or -errno (EIO). */
int scd_config_print(const struct scd_config *cfg, FILE *f);

/* The shipped config file: every key at its default with its documentation (etc/scourd.conf is
 * this output). 0 or -EIO. */
int scd_config_write_template(FILE *f);
/* The key reference of scourd.conf(5) (roff: one .SS per section, one .TP per key), the part
 * between its "generated" markers. 0 or -EIO. */
int scd_config_write_man_keys(FILE *f);

/* SIGHUP: merges a reloaded file into the running config. old_file is the config as the file
 * said at the last (re)load, new_file as it says now, running what runs (the file plus the
 * command line's overrides). For each key that differs between old_file and new_file: a key
 * the table marks live takes the new value in ret, any other keeps the running one; on_change
 * (if not NULL) is called once per such key with its old and new value texts and whether it
 * was applied. Keys that did not change in the file keep the running value. Returns the number
 * of changed keys. ret may be running. */
typedef void (*scd_config_change_fn)(void *ctx, const char *section, const char *key,
                                     const char *old_value, const char *new_value, bool applied);
int scd_config_reload_merge(const struct scd_config *old_file, const struct scd_config *new_file,
                            const struct scd_config *running, struct scd_config *ret,
                            scd_config_change_fn on_change, void *ctx);

/* Field-by-field equality of every key (strings compared as strings). */
bool scd_config_equal(const struct scd_config *a, const struct scd_config *b);

/* Derived values, for the modules that consume the config (cfg assumed valid). */
unsigned scd_config_segment_samples(const struct scd_config *cfg); /* segment_s * fs */
unsigned scd_config_welch_noverlap(const struct scd_config *cfg);  /* floor(overlap*nperseg) */
double scd_config_analysis_rate_hz(const struct scd_config *cfg);  /* fs / decimation */

/* Names of enum values as written in the file ("hann", "ttest", "info", ...), or NULL. */
const char *scd_config_window_name(enum scd_cfg_window w);
const char *scd_config_msr_name(enum scd_cfg_msr m);
const char *scd_config_test_name(enum scd_cfg_test t);
const char *scd_config_log_level_name(enum scd_cfg_log_level l);
const char *scd_config_commands_name(enum scd_cfg_commands c);

#endif
