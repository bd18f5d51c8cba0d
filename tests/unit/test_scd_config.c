/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* Unit tests of the daemon configuration (daemon/lib/scd_config).
 *
 * Independent expectations:
 * - defaults: the figures written in DESIGN.md and in the task (fs 100 Hz, 100 s segments, 10 per
 *   window, band 0.8-3 Hz, Welch Hann 2048/8192, IDs 0x180/0x280 + node 1..3, MQTT 1883 QoS 1,
 *   /var/lib/scourd), typed in here by hand, not taken from the code;
 * - bad files: each hand-written file comes with the exact message a reader should get, worked
 *   out by hand from the documented format "<file>:<line>: [<section>] <key>: <what>" (the line
 *   counted by hand in the text, the range from the header's documentation);
 * - the shipped etc/scourd.conf must equal the defaults field by field but for the six [mqtt]
 *   keys of the gateway broker's scourd account (values typed in from etc/mosquitto/README.md),
 *   contain every key as an active line with a comment above it;
 * - round trips: print -> parse -> print must give the same text and an equal struct, for the
 *   defaults and for a hand-written file whose every key differs from its default (checked line
 *   by line against the printed defaults, so a key the printer or parser forgot fails).
 * Comparisons are exact (strings, integers, doubles read from the same text): zero tolerance,
 * because the printer promises the shortest text that reads back to the same double.
 */
#include <errno.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <libgen.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmocka.h>

#include "daemon/lib/scd_config.h"
#include "daemon/lib/scd_config_keys.h"
#include "tests/unit/test_print_string.h"

static int config_print(FILE *f, const void *cfg)
{
    return scd_config_print(cfg, f);
}

static const char *top_dir(void)
{
    const char *t = getenv("SCOURWATCH_TOP");
    return t && *t ? t : NULL;
}

/* etc/scourd.conf: from $SCOURWATCH_TOP (run-tests.sh exports it), else relative to this
 * source file (when run from the top), else relative to the binary (BUILD/tests/<name>). */
static void shipped_path(char *buf, size_t size)
{
    if (top_dir()) {
        snprintf(buf, size, "%s/etc/scourd.conf", top_dir());
        return;
    }
    const char *src = __FILE__; /* tests/unit/test_scd_config.c, relative to the top */
    const char *slash = strrchr(src, '/');
    snprintf(buf, size, "%.*s/../../etc/scourd.conf", slash ? (int)(slash - src) : 1,
             slash ? src : ".");
    if (access(buf, R_OK) == 0)
        return;
    char exe[2048];
    ssize_t n = readlink("/proc/self/exe", exe, sizeof(exe) - 1);
    if (n > 0) {
        exe[n] = '\0';
        snprintf(buf, size, "%s/../../etc/scourd.conf", dirname(exe));
    }
}

static void test_defaults_match_design(void **state)
{
    (void)state;
    struct scd_config c;
    char err[256] = "";
    scd_config_defaults(&c);
    assert_int_equal(scd_config_validate(&c, err, sizeof(err)), 0);
    assert_string_equal(err, "");
    assert_string_equal(c.can.interface, "can0");
    assert_false(c.can.fd);
    assert_int_equal(c.can.node[0], 1);
    assert_int_equal(c.can.node[1], 2);
    assert_int_equal(c.can.node[2], 3);
    assert_int_equal(c.can.sample_base_id, 0x180);
    assert_int_equal(c.can.status_base_id, 0x280);
    for (int i = 0; i < 3; i++) {
        assert_true(c.sensors[i].scale == 1e-5);
        assert_int_equal(c.sensors[i].sign, 1);
    }
    assert_string_equal(c.sensors[1].name, "S2");
    assert_true(c.analysis.sample_rate_hz == 100);
    assert_true(c.analysis.segment_s == 100);
    assert_int_equal(c.analysis.segments_per_window, 10);
    assert_true(c.analysis.band_low_hz == 0.8);
    assert_true(c.analysis.band_high_hz == 3.0);
    assert_int_equal(c.analysis.welch_nperseg, 2048);
    assert_int_equal(c.analysis.welch_nfft, 8192);
    assert_int_equal(c.analysis.window, SCD_CFG_WINDOW_HANN);
    assert_int_equal(c.analysis.decimation, 1);
    assert_int_equal(c.analysis.max_gap_interp_samples, 4); /* the loss study, DETECTION.md */
    assert_true(c.analysis.min_valid_fraction == 0.5);
    assert_int_equal(c.analysis.late_horizon_samples, 200);
    assert_int_equal(c.decision.baseline_windows, 5); /* DESIGN: baseline pooled over 5 */
    assert_int_equal(c.decision.current_windows, 2);  /* DESIGN: latest 2 tested together */
    assert_int_equal(c.decision.test, SCD_CFG_TEST_TTEST);
    assert_true(c.decision.alpha == 0.01);
    assert_int_equal(c.compensation.mode, SCD_CFG_COMP_AUTO); /* the study */
    assert_true(c.compensation.training_h == 48); /* issue 11: at least a day; the study */
    assert_true(c.compensation.range_margin_c == 2 && c.compensation.range_margin_rel == 0.01);
    assert_true(c.compensation.tau_fast_h == 0 && c.compensation.tau_mid_h == 3 &&
                c.compensation.tau_slow_h == 12);
    assert_int_equal(c.compensation.min_windows_per_param, 5);
    assert_true(c.compensation.ridge == 0.01);
    assert_true(c.compensation.temp_min_c == -50 && c.compensation.temp_max_c == 80);
    assert_int_equal(c.compensation.stuck_windows, 22);
    assert_true(c.compensation.f2_band_low_hz == 4.6 && c.compensation.f3_band_high_hz == 9);
    assert_int_equal(c.calibration.n, 0);
    assert_string_equal(c.mqtt.host, "localhost");
    assert_int_equal(c.mqtt.port, 1883);
    assert_int_equal(c.mqtt.qos, 1);
    assert_string_equal(c.mqtt.base_topic, "scourwatch/bridge1");
    assert_false(c.mqtt.tls);
    assert_int_equal(c.mqtt.commands, SCD_CFG_COMMANDS_AUTHENTICATED);
    assert_string_equal(scd_config_commands_name(SCD_CFG_COMMANDS_ALWAYS), "always");
    assert_string_equal(c.state.directory, "/var/lib/scourd");
    assert_int_equal(c.log.level, SCD_CFG_LOG_INFO);
    /* Derived figures: 100 s * 100 Hz; half of 2048; no decimation. */
    assert_int_equal(scd_config_segment_samples(&c), 10000);
    assert_int_equal(scd_config_welch_noverlap(&c), 1024);
    assert_true(scd_config_analysis_rate_hz(&c) == 100);
    assert_string_equal(scd_config_window_name(SCD_CFG_WINDOW_RECT), "rect");
    assert_string_equal(scd_config_msr_name(SCD_CFG_MSR_CROSS), "cross");
    assert_string_equal(scd_config_test_name(SCD_CFG_TEST_KSIGMA), "ksigma");
    assert_string_equal(scd_config_log_level_name(SCD_CFG_LOG_WARNING), "warning");
    assert_null(scd_config_log_level_name((enum scd_cfg_log_level)42));
}

static void test_shipped_conf_is_defaults(void **state)
{
    (void)state;
    char path[4096], err[512] = "";
    struct scd_config def, c;
    shipped_path(path, sizeof(path));
    scd_config_defaults(&def);
    /* ... but for the gateway broker's scourd account (etc/mosquitto/README.md), typed in here */
    snprintf(def.mqtt.host, sizeof(def.mqtt.host), "127.0.0.1");
    def.mqtt.port = 8883;
    snprintf(def.mqtt.username, sizeof(def.mqtt.username), "scourd");
    snprintf(def.mqtt.password_file, sizeof(def.mqtt.password_file), "mqtt-password");
    def.mqtt.tls = true;
    snprintf(def.mqtt.tls_ca_file, sizeof(def.mqtt.tls_ca_file), "/etc/mosquitto/certs/ca.crt");
    int r = scd_config_load(path, &c, err, sizeof(err));
    if (r != 0)
        fail_msg("%s: %d %s", path, r, err);
    assert_true(scd_config_equal(&c, &def));
    char *a = test_print_string(config_print, &def), *b = test_print_string(config_print, &c);
    assert_string_equal(a, b);

    /* Every key is an active line of the shipped file, with a comment above its block. */
    FILE *f = fopen(path, "r");
    assert_non_null(f);
    char *lines[1000];
    size_t nl = 0, cap = 0;
    char *l = NULL;
    while (nl < 1000 && getline(&l, &cap, f) > 0) {
        l[strcspn(l, "\n")] = '\0';
        lines[nl++] = l;
        l = NULL;
        cap = 0;
    }
    free(l);
    fclose(f);
    size_t found = 0;
    for (size_t i = 0; i < scd_config_nkeys; i++) {
        const struct scd_config_key *k = &scd_config_keys[i];
        if (k->type == SCD_KT_CAL)
            continue; /* no default points: documented with a commented example */
        size_t klen = strlen(k->name), at = nl;
        for (size_t j = 0; j < nl && at == nl; j++)
            if (strncmp(lines[j], k->name, klen) == 0 && strncmp(lines[j] + klen, " =", 2) == 0)
                at = j;
        if (at == nl)
            fail_msg("key %s missing from %s", k->name, path);
        /* walk back over the key lines of its block to the comment above them */
        size_t j = at;
        while (j > 0 && lines[j - 1][0] && lines[j - 1][0] != '#' && lines[j - 1][0] != '[')
            j--;
        if (j == 0 || lines[j - 1][0] != '#')
            fail_msg("no comment above %s in %s", k->name, path);
        found++;
    }
    for (size_t j = 0; j < nl; j++)
        free(lines[j]);
    assert_int_equal(found, scd_config_nkeys - 1);
    free(a);
    free(b);
}

struct bad_case {
    const char *text;
    const char *msg;
};

static const struct bad_case bad_cases[] = {
    /* sections and keys */
    {"[can]\ninterface = can0\n[cna]\n",
     "bad.conf:3: [cna]: unknown section (did you mean [can]?)"},
    {"[foo]\n", "bad.conf:1: [foo]: unknown section"},
    {"[ can ]\nfd = 1\n", "bad.conf:1: [ can ]: unknown section (did you mean [can]?)"},
    {"[can]\ninterfce = can1\n",
     "bad.conf:2: [can] interfce: unknown key (did you mean interface?)"},
    {"[can]\nport = 1883\n", "bad.conf:2: [can] port: unknown key (did you mean [mqtt] port?)"},
    {"[log]\ncolour = red\n", "bad.conf:2: [log] colour: unknown key"},
    {"[can]\nfd = true\n\n# c\nfd = false\n",
     "bad.conf:5: [can] fd: duplicate key (first set at line 2)"},
    {"[can]\nfd = 1\n[log]\nlevel = info\n[can]\nfd = 0\n",
     "bad.conf:6: [can] fd: duplicate key (first set at line 2)"},
    /* indented lines are plain keys, never continuations of the previous value */
    {"[can]\nfd = true\n    node_s1 = 5\n  node_s1 = 6\n",
     "bad.conf:4: [can] node_s1: duplicate key (first set at line 3)"},
    {"[can]\nfd = true\n\rnode_s1 = 0\n",
     "bad.conf:3: [can] node_s1: value 0 out of range (1 <= x <= 127)"},
    {"fd = true\n", "bad.conf:1: fd: key before any [section]"},
    {"[can]\n= 5\n", "bad.conf:2: no key name before '='"},
    {"[can]\ninterface can0\n", "bad.conf:2: expected 'key = value', '[section]' or a comment"},
    {"[can\n", "bad.conf:1: section header without closing ']'"},
    {"[can] x\n", "bad.conf:1: [can]: text after ']'"},
    /* the first error wins, whoever finds it (inih's syntax check or ours) */
    {"[can]\nbogus line\nfd = maybe\n",
     "bad.conf:2: expected 'key = value', '[section]' or a comment"},
    {"[can]\nfd = maybe\nbogus line\n", "bad.conf:2: [can] fd: invalid boolean 'maybe' (expected "
                                        "true, false, yes, no, 1 or 0)"},
    {"[mqtt]\nusername = u\npassword = secret\n",
     "bad.conf:3: [mqtt] password: inline passwords are not accepted; put the password in a file "
     "named by password_file"},
    /* numbers */
    {"[analysis]\nsample_rate_hz = fast\n",
     "bad.conf:2: [analysis] sample_rate_hz: invalid number 'fast'"},
    {"[analysis]\nsample_rate_hz = 100Hz\n",
     "bad.conf:2: [analysis] sample_rate_hz: invalid number '100Hz'"},
    {"[mqtt]\nport = 1883.5\n", "bad.conf:2: [mqtt] port: invalid integer '1883.5'"},
    {"[mqtt]\nport = 70000\n",
     "bad.conf:2: [mqtt] port: value 70000 out of range (1 <= x <= 65535)"},
    {"[mqtt]\nqos = -1\n", "bad.conf:2: [mqtt] qos: value -1 out of range (0 <= x <= 2)"},
    {"[state]\nhistory_max = 99999999999999999999\n",
     "bad.conf:2: [state] history_max: value 99999999999999999999 out of range (1 <= x <= "
     "10000000)"},
    {"[analysis]\nband_low_hz = nan\n",
     "bad.conf:2: [analysis] band_low_hz: 'nan' is not a finite number"},
    {"[decision]\nk = -inf\n", "bad.conf:2: [decision] k: '-inf' is not a finite number"},
    {"[decision]\nalpha = 0x1p-7\n", "bad.conf:2: [decision] alpha: invalid number '0x1p-7'"},
    {"[decision]\nalpha = 0,01\n", "bad.conf:2: [decision] alpha: invalid number '0,01'"},
    /* the rules of drivers/drv_text.h: the names of non-finite values (whole, any case, signed),
     * anything else that is not a number is invalid, hexadecimal only for CAN IDs */
    {"[decision]\nk = +Infinity\n", "bad.conf:2: [decision] k: '+Infinity' is not a finite number"},
    {"[decision]\nk = 1nan\n", "bad.conf:2: [decision] k: invalid number '1nan'"},
    {"[decision]\nk = 1e-400\n",
     "bad.conf:2: [decision] k: value 1e-400 out of range (0 < x <= 100)"},
    {"[mqtt]\nport = 0x50\n", "bad.conf:2: [mqtt] port: invalid integer '0x50'"},
    {"[can]\nsample_base_id = -0x10\n",
     "bad.conf:2: [can] sample_base_id: invalid integer '-0x10'"},
    {"[calibration]\npoint = 0, nan, 1.425\n",
     "bad.conf:2: [calibration] point: expected 'depth_m, msr, f_hz[, sd_rel_msr, sd_rel_f]', got "
     "'0, nan, 1.425'"},
    {"[calibration]\npoint = 0, 0.095, 1.425, 2\n",
     "bad.conf:2: [calibration] point: expected 'depth_m, msr, f_hz[, sd_rel_msr, sd_rel_f]', got "
     "'0, 0.095, 1.425, 2'"},
    {"[calibration]\npoint = 0,, 1.425\n", "bad.conf:2: [calibration] point: expected 'depth_m, "
                                           "msr, f_hz[, sd_rel_msr, sd_rel_f]', got '0,, 1.425'"},
    {"[analysis]\nsegment_s = 1e999\n",
     "bad.conf:2: [analysis] segment_s: value 1e999 out of range (1 <= x <= 86400)"},
    {"[decision]\nalpha = 0.5000001\n",
     "bad.conf:2: [decision] alpha: value 0.5000001 out of range (0 < x <= 0.5)"},
    {"[decision]\nmin_rel_change_f = 1\n",
     "bad.conf:2: [decision] min_rel_change_f: value 1 out of range (0 <= x < 1)"},
    {"[can]\nrx_batch =\n", "bad.conf:2: [can] rx_batch: empty value"},
    {"[can]\nnode_s1 = 0\n", "bad.conf:2: [can] node_s1: value 0 out of range (1 <= x <= 127)"},
    {"[can]\nsample_base_id = 0x18G\n",
     "bad.conf:2: [can] sample_base_id: invalid integer '0x18G'"},
    {"[can]\nsample_base_id = 0x800\n",
     "bad.conf:2: [can] sample_base_id: value 0x800 out of range (0x000 <= x <= 0x7FF)"},
    {"[sensors]\ns2_sign = 0\n", "bad.conf:2: [sensors] s2_sign: value 0 out of range (-1 or +1)"},
    {"[sensors]\ns1_scale = 0\n",
     "bad.conf:2: [sensors] s1_scale: value 0 out of range (1e-12 <= x <= 1)"},
    {"[analysis]\nwelch_nfft = 8191\n",
     "bad.conf:2: [analysis] welch_nfft: value 8191 is not even"},
    /* booleans, enums, strings */
    {"[can]\nfd = maybe\n",
     "bad.conf:2: [can] fd: invalid boolean 'maybe' (expected true, false, yes, no, 1 or 0)"},
    {"[analysis]\nwelch_window = blackman\n",
     "bad.conf:2: [analysis] welch_window: invalid value 'blackman' (expected hann, hamming or "
     "rect)"},
    {"[log]\nlevel = verbose\n", "bad.conf:2: [log] level: invalid value 'verbose' (expected err, "
                                 "warning, notice, info or debug)"},
    {"[can]\ninterface = \n", "bad.conf:2: [can] interface: empty value"},
    {"[can]\ninterface = can0123456789abcd\n",
     "bad.conf:2: [can] interface: value too long (at most 15 characters)"},
    {"[can]\ninterface = can 0\n", "bad.conf:2: [can] interface: whitespace in value"},
    {"[sensors]\ns1_name = a\tb\n",
     "bad.conf:2: [sensors] s1_name: control character 0x09 in value"},
    {"[mqtt]\nbridge_id = a/b\n",
     "bad.conf:2: [mqtt] bridge_id: invalid character '/' (letters, digits, '-' and '_' only)"},
    {"[mqtt]\nbase_topic = a/#\n", "bad.conf:2: [mqtt] base_topic: '#' is not allowed in a topic"},
    {"[mqtt]\nbase_topic = /a\n",
     "bad.conf:2: [mqtt] base_topic: leading or trailing '/' in topic"},
    /* found by fuzz_scd_config: "key =;x" keeps ";x" (no space before ';'), but printed as
     * "key = ;x" it would read back empty; such values are refused */
    {"[mqtt]\nbase_topic =;l;\n",
     "bad.conf:2: [mqtt] base_topic: value starting with ';' (it would read as a comment)"},
    /* cross-field constraints */
    {"[analysis]\nband_high_hz = 80\n",
     "bad.conf:2: [analysis] band_high_hz: value 80 out of range (band_low_hz < x < "
     "sample_rate_hz/2 = 50)"},
    /* 100 Hz / 50 / 2 = 1 Hz: the default band's top no longer fits; decimation is to blame */
    {"[analysis]\n\ndecimation = 50\n",
     "bad.conf:3: [analysis] band_high_hz: value 3 out of range (band_low_hz < x < "
     "sample_rate_hz/decimation/2 = 1)"},
    {"[analysis]\nband_low_hz = 3\n",
     "bad.conf:2: [analysis] band_low_hz: value 3 out of range (0 < x < band_high_hz = 3)"},
    {"[analysis]\nwelch_nfft = 1024\n", "bad.conf:2: [analysis] welch_nfft: value 1024 out of "
                                        "range (welch_nperseg = 2048 <= x <= 1048576)"},
    {"[analysis]\nsegment_s = 10\n", "bad.conf:2: [analysis] welch_nperseg: value 2048 out of "
                                     "range (16 <= x <= segment samples = 1000)"},
    {"[analysis]\nsegment_s = 100.005\n", "bad.conf:2: [analysis] segment_s: value 100.005 is not "
                                          "a whole number of samples at sample_rate_hz = 100"},
    {"[analysis]\ndecimation = 3\n",
     "bad.conf:2: [analysis] decimation: value 3 does not divide the 10000 samples of a segment"},
    {"[can]\nnode_s3 = 1\n", "bad.conf:2: [can] node_s3: value 1 already used by node_s1"},
    {"[can]\nstatus_base_id = 0x7FE\n", "bad.conf:2: [can] status_base_id: value 0x7FE + node 3 = "
                                        "0x801 exceeds the 11-bit ID 0x7FF"},
    {"[can]\nstatus_base_id = 0x181\n", "bad.conf:2: [can] status_base_id: value 0x181: status ID "
                                        "0x182 of node_s1 is the sample ID of node_s2"},
    {"[analysis]\nsegments_per_window = 4\n",
     "bad.conf:2: [decision] min_window_segments: value 6 out of range (2 <= x <= "
     "segments_per_window = 4)"},
    {"[mqtt]\nreconnect_min_s = 120\n", "bad.conf:2: [mqtt] reconnect_max_s: value 60 out of range "
                                        "(reconnect_min_s = 120 <= x <= 3600)"},
    {"[mqtt]\ntls = yes\n", "bad.conf:2: [mqtt] tls: true needs tls_ca_file"},
    {"[mqtt]\ntls_cert_file = /etc/c.pem\n",
     "bad.conf:2: [mqtt] tls_cert_file: needs tls_key_file"},
    {"[mqtt]\npassword_file = /etc/p\n", "bad.conf:2: [mqtt] password_file: needs username"},
    {"[mqtt]\nusername = u\npassword_file = etc/p\n",
     "bad.conf:3: [mqtt] password_file: 'etc/p' is neither an absolute path nor a credential "
     "name ([A-Za-z0-9_.-], not starting with '.')"},
    {"[mqtt]\nusername = u\npassword_file = ../p\n",
     "bad.conf:3: [mqtt] password_file: '../p' is neither an absolute path nor a credential "
     "name ([A-Za-z0-9_.-], not starting with '.')"},
    /* calibration curve */
    {"[calibration]\npoint = 0, 0.095\n", "bad.conf:2: [calibration] point: expected 'depth_m, "
                                          "msr, f_hz[, sd_rel_msr, sd_rel_f]', got '0, 0.095'"},
    {"[calibration]\npoint = 0.5, 0.094, 1.42\n",
     "bad.conf:2: [calibration] point: depth 0.5: the first point must be at depth 0"},
    {"[calibration]\npoint = 0, 0.095, 1.425\npoint = 0.5, 0.094, 1.42\npoint = 0.5, 0.091, 1.41\n",
     "bad.conf:4: [calibration] point: depth 0.5 not above the previous point's 0.5"},
    {"[calibration]\npoint = 0, 0.095, 1.425\npoint = 0.5, 0.094, 1.42\npoint = 1, 0.096, 1.41\n",
     "bad.conf:4: [calibration] point: msr 0.096 breaks the strictly monotone curve"},
    {"[calibration]\npoint = 0, 0.095, 1.425\n",
     "bad.conf:2: [calibration] point: a curve needs at least 2 points"},
};

static void test_bad_files(void **state)
{
    (void)state;
    size_t n = sizeof(bad_cases) / sizeof(bad_cases[0]);
    assert_true(n >= 20);
    for (size_t i = 0; i < n; i++) {
        struct scd_config c, sentinel;
        char err[512];
        memset(&c, 0xA5, sizeof(c));
        memset(&sentinel, 0xA5, sizeof(sentinel));
        memset(err, 0, sizeof(err));
        int r = scd_config_parse_string(bad_cases[i].text, "bad.conf", &c, err, sizeof(err));
        if (r != -EINVAL || strcmp(err, bad_cases[i].msg) != 0)
            fail_msg("case %zu: got %d '%s'\n  expected -EINVAL '%s'", i, r, err, bad_cases[i].msg);
        /* ret_cfg untouched on failure */
        assert_memory_equal(&c, &sentinel, sizeof(c));
    }
}

/* Lines of exactly SCD_CONFIG_LINE_MAX characters pass, one more is refused; line counting
 * stays right after a long line and in a CRLF file. */
static void test_line_length(void **state)
{
    (void)state;
    char text[600], err[512];
    struct scd_config c;
    char longest[SCD_CONFIG_LINE_MAX + 1];
    memset(longest, 'b', SCD_CONFIG_LINE_MAX);
    longest[0] = '#';
    longest[SCD_CONFIG_LINE_MAX] = '\0';
    snprintf(text, sizeof(text), "[can]\r\n%s\r\nfd = maybe\r\n", longest);
    assert_int_equal(scd_config_parse_string(text, "bad.conf", &c, err, sizeof(err)), -EINVAL);
    assert_string_equal(err, "bad.conf:3: [can] fd: invalid boolean 'maybe' (expected true, "
                             "false, yes, no, 1 or 0)");
    snprintf(text, sizeof(text), "[can]\n%sb\nfd = maybe\n", longest);
    assert_int_equal(scd_config_parse_string(text, "bad.conf", &c, err, sizeof(err)), -EINVAL);
    assert_string_equal(err, "bad.conf:2: line longer than 190 characters");
    /* a long value line: the string limit speaks first when the line fits */
    snprintf(text, sizeof(text), "[state]\ndirectory = /%.150s\n", longest);
    assert_int_equal(scd_config_parse_string(text, "bad.conf", &c, err, sizeof(err)), -EINVAL);
    assert_string_equal(err, "bad.conf:2: [state] directory: value too long (at most 127 "
                             "characters)");
}

static char *write_temp(const char *content, size_t len)
{
    char *path = strdup("/tmp/test_scd_config_XXXXXX");
    int fd = mkstemp(path);
    assert_true(fd >= 0);
    assert_int_equal(write(fd, content, len), (ssize_t)len);
    close(fd);
    return path;
}

static void test_io_errors(void **state)
{
    (void)state;
    struct scd_config c;
    char err[512];

    assert_int_equal(scd_config_load("/nonexistent/scourd.conf", &c, err, sizeof(err)), -ENOENT);
    assert_string_equal(err, "/nonexistent/scourd.conf: No such file or directory");
    assert_int_equal(scd_config_load("/tmp", &c, err, sizeof(err)), -EISDIR);
    assert_string_equal(err, "/tmp: Is a directory");
    /* a FIFO (no writer: a blocking open would wait forever) and a character device */
    char fifo[] = "/tmp/test_scd_config_fifo_XXXXXX";
    int tfd = mkstemp(fifo);
    assert_true(tfd >= 0);
    close(tfd);
    unlink(fifo);
    assert_int_equal(mkfifo(fifo, 0600), 0);
    assert_int_equal(scd_config_load(fifo, &c, err, sizeof(err)), -EINVAL);
    char want[128];
    snprintf(want, sizeof(want), "%s: not a regular file", fifo);
    assert_string_equal(err, want);
    unlink(fifo);
    assert_int_equal(scd_config_load("/dev/null", &c, err, sizeof(err)), -EINVAL);
    assert_string_equal(err, "/dev/null: not a regular file");

    static const char nul_text[] = "[can]\nfd = t\0rue\n";
    char *p = write_temp(nul_text, sizeof(nul_text) - 1);
    char expect[600];
    assert_int_equal(scd_config_load(p, &c, err, sizeof(err)), -EINVAL);
    snprintf(expect, sizeof(expect), "%s:2: NUL byte in line", p);
    assert_string_equal(err, expect);
    unlink(p);
    free(p);

    size_t big = SCD_CONFIG_FILE_MAX + 1;
    char *blob = malloc(big);
    assert_non_null(blob);
    memset(blob, '\n', big);
    p = write_temp(blob, big);
    assert_int_equal(scd_config_load(p, &c, err, sizeof(err)), -EFBIG);
    snprintf(expect, sizeof(expect), "%s: file larger than 1048576 bytes", p);
    assert_string_equal(err, expect);
    unlink(p);
    free(p);
    /* Exactly the limit is fine (empty lines only: the defaults). */
    p = write_temp(blob, big - 1);
    assert_int_equal(scd_config_load(p, &c, err, sizeof(err)), 0);
    unlink(p);
    free(p);
    free(blob);

    /* A bad file through load names the path and line like parse_string. */
    p = write_temp("[log]\nlevel = loud\n", 19);
    assert_int_equal(scd_config_load(p, &c, err, sizeof(err)), -EINVAL);
    snprintf(expect, sizeof(expect),
             "%s:2: [log] level: invalid value 'loud' (expected err, warning, notice, info or "
             "debug)",
             p);
    assert_string_equal(err, expect);
    unlink(p);
    free(p);

    /* A small err buffer gets a truncated, terminated message. */
    char small[8];
    assert_int_equal(
        scd_config_parse_string("[log]\nlevel = x\n", "bad.conf", &c, small, sizeof(small)),
        -EINVAL);
    assert_string_equal(small, "bad.con");
}

/* Every accepted spelling, and what it must mean. */
static void test_syntax_accepted(void **state)
{
    (void)state;
    static const char text[] = "\xEF\xBB\xBF# BOM first\r\n"
                               "[can]\r\n"
                               "  interface = vcan0   ; inline comment\r\n"
                               "\tfd: yes\r\n"
                               "sample_base_id = 384\r\n"
                               "status_base_id = 0x2a0\r\n"
                               "; comment\n"
                               "[analysis]\n"
                               "sample_rate_hz = 1e2\n"
                               "band_low_hz = .9\n"
                               "welch_window = HAMMING\n"
                               "welch_detrend = No\n"
                               "[sensors]\n"
                               "s1_sign = -1\n"
                               "s1_scale = 2.5E-6\n"
                               "s2_name = pier top\n"
                               "[mqtt]\n"
                               "bridge_id = b7\n"
                               "password_file = /etc/a;b\n"
                               "username = u\n"
                               "[calibration]\n"
                               "point = 0,0.095,1.425\n"
                               "point =  1 , 0.091 , 1.41 \n"
                               "[log]\n"
                               "[can]\n"
                               "rx_batch = 1\n";
    struct scd_config c;
    char err[512] = "";
    int r = scd_config_parse_string(text, "ok.conf", &c, err, sizeof(err));
    if (r)
        fail_msg("%d %s", r, err);
    assert_string_equal(c.can.interface, "vcan0");
    assert_true(c.can.fd);
    assert_int_equal(c.can.sample_base_id, 0x180);
    assert_int_equal(c.can.status_base_id, 0x2A0);
    assert_int_equal(c.can.rx_batch, 1);
    assert_true(c.analysis.sample_rate_hz == 100);
    assert_true(c.analysis.band_low_hz == 0.9);
    assert_int_equal(c.analysis.window, SCD_CFG_WINDOW_HAMMING);
    assert_false(c.analysis.welch_detrend);
    assert_int_equal(c.sensors[0].sign, -1);
    assert_true(c.sensors[0].scale == 2.5e-6);
    assert_string_equal(c.sensors[1].name, "pier top");
    assert_string_equal(c.mqtt.password_file, "/etc/a;b");
    /* base topic and client id follow bridge_id when the file leaves them out */
    assert_string_equal(c.mqtt.base_topic, "scourwatch/b7");
    assert_string_equal(c.mqtt.client_id, "scourd-b7");
    assert_int_equal(c.calibration.n, 2);
    assert_true(c.calibration.point[1].depth_m == 1);
    assert_true(c.calibration.point[1].msr == 0.091);
    assert_true(c.calibration.point[1].f_hz == 1.41);

    /* explicit topic and id are kept as written */
    r = scd_config_parse_string("[mqtt]\nbridge_id = b7\nbase_topic = acme/b7\nclient_id = gw2\n",
                                "ok.conf", &c, err, sizeof(err));
    assert_int_equal(r, 0);
    assert_string_equal(c.mqtt.base_topic, "acme/b7");
    assert_string_equal(c.mqtt.client_id, "gw2");

    /* empty text and comments only: the defaults */
    struct scd_config def;
    scd_config_defaults(&def);
    assert_int_equal(scd_config_parse_string("", NULL, &c, err, sizeof(err)), 0);
    assert_true(scd_config_equal(&c, &def));
    assert_int_equal(scd_config_parse_string("# x\n\n;y\n", NULL, &c, err, sizeof(err)), 0);
    assert_true(scd_config_equal(&c, &def));
}

static void roundtrip(const struct scd_config *c)
{
    char err[512] = "";
    struct scd_config back;
    char *t1 = test_print_string(config_print, c);
    int r = scd_config_parse_string(t1, "printed", &back, err, sizeof(err));
    if (r)
        fail_msg("%d %s\n%s", r, err, t1);
    assert_true(scd_config_equal(c, &back));
    char *t2 = test_print_string(config_print, &back);
    assert_string_equal(t1, t2);
    free(t1);
    free(t2);
}

/* password_file: an absolute path or a systemd credential name (scourd resolves the latter
 * against $CREDENTIALS_DIRECTORY); both parse and are kept as written. */
static void test_password_credential(void **state)
{
    (void)state;
    static const char *const ok[] = {"mqtt-password", "river_x.pw", "/etc/scourd/mqtt.password"};
    for (size_t i = 0; i < sizeof(ok) / sizeof(ok[0]); i++) {
        char text[256];
        snprintf(text, sizeof(text), "[mqtt]\nusername = u\npassword_file = %s\n", ok[i]);
        struct scd_config c;
        char err[512] = "";
        int r = scd_config_parse_string(text, "ok.conf", &c, err, sizeof(err));
        if (r)
            fail_msg("%s: %d %s", ok[i], r, err);
        assert_string_equal(c.mqtt.password_file, ok[i]);
    }
}

static void test_roundtrip_defaults(void **state)
{
    (void)state;
    struct scd_config c;
    scd_config_defaults(&c);
    roundtrip(&c);
}

static const char NON_DEFAULT[] = "[can]\n"
                                  "interface = vcan7\n"
                                  "fd = true\n"
                                  "node_s1 = 10\n"
                                  "node_s2 = 11\n"
                                  "node_s3 = 12\n"
                                  "sample_base_id = 0x100\n"
                                  "status_base_id = 0x300\n"
                                  "rcvbuf_bytes = 8388608\n"
                                  "rx_batch = 32\n"
                                  "node_timeout_s = 2.5\n"
                                  "stall_timeout_s = 120\n"
                                  "reopen_s = 0.25\n"
                                  "[sensors]\n"
                                  "s1_name = left span\n"
                                  "s1_scale = 2.5e-06\n"
                                  "s1_sign = -1\n"
                                  "s2_name = pier\n"
                                  "s2_scale = 3e-05\n"
                                  "s2_sign = -1\n"
                                  "s3_name = right\n"
                                  "s3_scale = 7.8125e-06\n"
                                  "s3_sign = -1\n"
                                  "[analysis]\n"
                                  "sample_rate_hz = 200\n"
                                  "segment_s = 50\n"
                                  "segments_per_window = 12\n"
                                  "band_low_hz = 1.1\n"
                                  "band_high_hz = 2.7\n"
                                  "welch_nperseg = 1000\n"
                                  "welch_overlap = 0.25\n"
                                  "welch_nfft = 4096\n"
                                  "welch_window = hamming\n"
                                  "welch_detrend = false\n"
                                  "decimation = 2\n"
                                  "msr_estimator = svd\n"
                                  "msr_nodes = s1s3\n"
                                  "max_gap_interp_samples = 8\n"
                                  "min_valid_fraction = 0.9\n"
                                  "late_horizon_samples = 50\n"
                                  "[decision]\n"
                                  "baseline_windows = 8\n"
                                  "current_windows = 3\n"
                                  "test = ksigma\n"
                                  "k = 4.5\n"
                                  "alpha = 0.05\n"
                                  "min_rel_change_f = 0.01\n"
                                  "min_rel_change_msr = 0.03\n"
                                  "raise_windows = 3\n"
                                  "raise_windows_warning = 4\n"
                                  "clear_windows = 4\n"
                                  "min_window_segments = 8\n"
                                  "[compensation]\n"
                                  "mode = covariates\n"
                                  "training_h = 36\n"
                                  "tau_fast_h = 0.5\n"
                                  "tau_mid_h = 4\n"
                                  "tau_slow_h = 24\n"
                                  "min_windows_per_param = 8\n"
                                  "min_span_c = 5\n"
                                  "ridge = 0.1\n"
                                  "range_margin_c = 1.5\n"
                                  "range_margin_rel = 0.02\n"
                                  "temp_min_c = -40\n"
                                  "temp_max_c = 60\n"
                                  "stuck_windows = 30\n"
                                  "stuck_tol_c = 0.01\n"
                                  "max_leverage_ratio = 5\n"
                                  "daily_mean_h = 12\n"
                                  "learning_h = 100\n"
                                  "learn_new_weather = false\n"
                                  "refit_h = 6\n"
                                  "f2_band_low_hz = 4\n"
                                  "f2_band_high_hz = 6\n"
                                  "f3_band_low_hz = 7\n"
                                  "f3_band_high_hz = 9.5\n"
                                  "[calibration]\n"
                                  "point = 0, 0.095, 1.425\n"
                                  "point = 1, 0.091, 1.4\n"
                                  "point = 2, 0.082, 1.36\n"
                                  "[mqtt]\n"
                                  "host = broker.example.org\n"
                                  "port = 8883\n"
                                  "bridge_id = A7-north\n"
                                  "base_topic = acme/bridges/a7\n"
                                  "client_id = scourd-a7-gw2\n"
                                  "keepalive_s = 30\n"
                                  "qos = 2\n"
                                  "username = scourd\n"
                                  "password_file = /etc/scourd/mqtt.pass\n"
                                  "tls = true\n"
                                  "tls_ca_file = /etc/scourd/ca.pem\n"
                                  "tls_cert_file = /etc/scourd/client.pem\n"
                                  "tls_key_file = /etc/scourd/client.key\n"
                                  "reconnect_min_s = 2\n"
                                  "reconnect_max_s = 300\n"
                                  "health_interval_s = 30\n"
                                  "commands = never\n"
                                  "ha_discovery_prefix = homeassistant\n"
                                  "[state]\n"
                                  "directory = /srv/scourd\n"
                                  "history_max = 5000\n"
                                  "outbox_max_bytes = 1048576\n"
                                  "pending_max_bytes = 65536\n"
                                  "[log]\n"
                                  "level = debug\n";

/* Next "key = ..." line of a printed config (skipping headers, blanks, points), or NULL. */
static char *next_key_line(char **save)
{
    char *l;
    while ((l = strsep(save, "\n")) != NULL)
        if (*l && *l != '[' && strncmp(l, "point =", 7) != 0)
            return l;
    return NULL;
}

static void test_roundtrip_every_key_changed(void **state)
{
    (void)state;
    struct scd_config c, def;
    char err[512] = "";
    int r = scd_config_parse_string(NON_DEFAULT, "nondefault.conf", &c, err, sizeof(err));
    if (r)
        fail_msg("%d %s", r, err);
    scd_config_defaults(&def);
    assert_int_equal(c.calibration.n, 3);
    assert_int_equal(c.analysis.decimation, 2);
    assert_true(scd_config_analysis_rate_hz(&c) == 100);
    assert_int_equal(scd_config_segment_samples(&c), 10000);
    assert_int_equal(scd_config_welch_noverlap(&c), 250);

    /* Key by key, the printed value differs from the printed default. */
    char *pc = test_print_string(config_print, &c), *pd = test_print_string(config_print, &def);
    char *sc = pc, *sd = pd, *lc, *ld;
    size_t keys = 0;
    while ((ld = next_key_line(&sd)) != NULL) {
        lc = next_key_line(&sc);
        assert_non_null(lc);
        size_t klen = strcspn(ld, "=");
        assert_memory_equal(lc, ld, klen); /* same key, same order */
        if (strcmp(lc, ld) == 0)
            fail_msg("key left at its default: %s", ld);
        keys++;
    }
    assert_null(next_key_line(&sc));
    assert_int_equal(keys, scd_config_nkeys - 1);
    free(pc);
    free(pd);
    roundtrip(&c);
}

/* scd_config_validate on structs built in code: same checks, no file or line. */
static void test_validate_struct(void **state)
{
    (void)state;
    struct scd_config c;
    char err[512];

    scd_config_defaults(&c);
    c.analysis.band_high_hz = 60;
    assert_int_equal(scd_config_validate(&c, err, sizeof(err)), -EINVAL);
    assert_string_equal(err, "[analysis] band_high_hz: value 60 out of range (band_low_hz < x < "
                             "sample_rate_hz/2 = 50)");

    scd_config_defaults(&c);
    c.mqtt.qos = 3;
    assert_int_equal(scd_config_validate(&c, err, sizeof(err)), -EINVAL);
    assert_string_equal(err, "[mqtt] qos: value 3 out of range (0 <= x <= 2)");

    /* strings the file syntax cannot carry are refused, so that print -> parse is exact */
    scd_config_defaults(&c);
    strcpy(c.state.directory, "/var/lib/a ;b");
    assert_int_equal(scd_config_validate(&c, err, sizeof(err)), -EINVAL);
    assert_string_equal(err, "[state] directory: ' ;' in value (it would start a comment)");
    strcpy(c.state.directory, "/var/lib/a ");
    assert_int_equal(scd_config_validate(&c, err, sizeof(err)), -EINVAL);
    assert_string_equal(err, "[state] directory: leading or trailing whitespace");

    scd_config_defaults(&c);
    c.mqtt.base_topic[0] = '\0'; /* derived keys are never empty in a struct */
    assert_int_equal(scd_config_validate(&c, err, sizeof(err)), -EINVAL);
    assert_string_equal(err, "[mqtt] base_topic: empty value");

    scd_config_defaults(&c);
    c.log.level = (enum scd_cfg_log_level)9;
    assert_int_equal(scd_config_validate(&c, err, sizeof(err)), -EINVAL);
    assert_string_equal(err, "[log] level: invalid value 9");

    scd_config_defaults(&c);
    c.calibration.n = 2;
    c.calibration.point[0] =
        (struct scd_config_cal_point){.depth_m = 0, .msr = 0.095, .f_hz = 1.425};
    c.calibration.point[1] =
        (struct scd_config_cal_point){.depth_m = 1, .msr = 0.091, .f_hz = 1.425};
    assert_int_equal(scd_config_validate(&c, err, sizeof(err)), -EINVAL);
    assert_string_equal(err, "[calibration] point: f_hz 1.425 breaks the strictly monotone curve");

    /* a struct with doubles that need all 17 digits still round-trips exactly */
    scd_config_defaults(&c);
    c.analysis.band_low_hz = 0.1 + 0.2; /* 0.30000000000000004 */
    c.sensors[2].scale = 1.0 / 3.0 * 1e-5;
    c.can.node_timeout_s = 1e-1 * 7;
    assert_int_equal(scd_config_validate(&c, err, sizeof(err)), 0);
    roundtrip(&c);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_defaults_match_design),
        cmocka_unit_test(test_shipped_conf_is_defaults),
        cmocka_unit_test(test_bad_files),
        cmocka_unit_test(test_line_length),
        cmocka_unit_test(test_io_errors),
        cmocka_unit_test(test_syntax_accepted),
        cmocka_unit_test(test_password_credential),
        cmocka_unit_test(test_roundtrip_defaults),
        cmocka_unit_test(test_roundtrip_every_key_changed),
        cmocka_unit_test(test_validate_struct),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
