/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* scd_config_table: the one table of configuration keys.
 *
 * Each row is everything known about a key: section, name, type, where it lives in struct
 * scd_config, its range, its default (as the text a file would hold, read by the same parser
 * as a file), its unit, its documentation, what it sets, and whether a SIGHUP applies it
 * (SCD_KF_LIVE) or it needs a restart. The parser, printer, validator, defaults, the reload
 * merge, etc/scourd.conf and the key reference of scourd.conf(5) (both generated:
 * scd_config_write_template, scd_config_write_man_keys; `make gen-config`) all come from here.
 *
 * Documentation text is plain: sentences, no markup; it is wrapped for the config file and
 * escaped for the man page by the writers.
 */
#include "daemon/lib/scd_config_keys.h"
#include "daemon/lib/scd_mqtt_util.h"

#define OFF(f)   offsetof(struct scd_config, f)
#define FSIZE(f) sizeof(((struct scd_config *)0)->f)

static const char *const window_names[] = {"hann", "hamming", "rect", NULL};
static const int window_vals[] = {SCD_CFG_WINDOW_HANN, SCD_CFG_WINDOW_HAMMING, SCD_CFG_WINDOW_RECT};
static const char *const msr_names[] = {"svd", "cross", "crossref", NULL};
static const int msr_vals[] = {SCD_CFG_MSR_SVD, SCD_CFG_MSR_CROSS, SCD_CFG_MSR_CROSSREF};
static const char *const msr_nodes_names[] = {"s1", "s1s3", NULL};
static const int msr_nodes_vals[] = {SCD_CFG_MSR_NODES_S1, SCD_CFG_MSR_NODES_S1S3};
static const char *const test_names[] = {"ksigma", "ttest", NULL};
static const int test_vals[] = {SCD_CFG_TEST_KSIGMA, SCD_CFG_TEST_TTEST};
static const char *const comp_names[] = {"off", "covariates", "output-only", "auto", NULL};
static const int comp_vals[] = {SCD_CFG_COMP_OFF, SCD_CFG_COMP_COVARIATES, SCD_CFG_COMP_OUTPUT_ONLY,
                                SCD_CFG_COMP_AUTO};
static const char *const commands_names[] = {"authenticated", "always", "never", NULL};
static const int commands_vals[] = {SCD_CFG_COMMANDS_AUTHENTICATED, SCD_CFG_COMMANDS_ALWAYS,
                                    SCD_CFG_COMMANDS_NEVER};
static const char *const log_names[] = {"err", "warning", "notice", "info", "debug", NULL};
static const int log_vals[] = {SCD_CFG_LOG_ERR, SCD_CFG_LOG_WARNING, SCD_CFG_LOG_NOTICE,
                               SCD_CFG_LOG_INFO, SCD_CFG_LOG_DEBUG};

/* Row heads; the rest of each row is given by name. */
#define K_BOOL(s, n, f) .section = s, .name = n, .type = SCD_KT_BOOL, .off = OFF(f)
#define K_NUM(s, n, t, f, lo, hi)                                                                  \
    .section = s, .name = n, .type = t, .off = OFF(f), .min = lo, .max = hi
#define K_STR(s, n, f) .section = s, .name = n, .type = SCD_KT_STR, .off = OFF(f), .size = FSIZE(f)
#define K_ENUM(s, n, f, names, vals)                                                               \
    .section = s, .name = n, .type = SCD_KT_ENUM, .off = OFF(f), .enum_names = names,              \
    .enum_vals = vals

#define SENSOR_KEYS(i, pfx, where)                                                                 \
    {K_STR("sensors", pfx "_name", sensors[i].name), .def = where, .live = true,                   \
     .doc = "Name of " where " in messages."},                                                     \
        {K_NUM("sensors", pfx "_scale", SCD_KT_DOUBLE, sensors[i].scale, 1e-12, 1),                \
         .def = "1e-05",                                                                           \
         .unit = "m/s^2 per LSB",                                                                  \
         .live = true,                                                                             \
         .sets = "drv_proto scale of the node's samples",                                          \
         .doc = "Scale of the 24-bit samples of " where "."},                                      \
    {                                                                                              \
        K_NUM("sensors", pfx "_sign", SCD_KT_SIGN, sensors[i].sign, -1, 1),                        \
            .def = "+1", .live = true,                                                             \
            .doc =                                                                                 \
                "Orientation: every sample of " where " is multiplied by it, so that all sensors " \
                "follow the axes of the bridge model (x to the right, y up)."                      \
    }

const struct scd_config_section scd_config_sections[] = {
    {"can", "The CAN bus and the sensor nodes (CAN protocol v1)."},
    {"sensors", "Per sensor S1, S2, S3: a name, the scale of its samples and its orientation."},
    {"analysis", "Segments, windows and the Frequency Domain Decomposition of each segment."},
    {"decision", "The verdict of each window against the commissioning baseline (scourd(8))."},
    {"compensation",
     "Temperature compensation of the verdict: a model of how f1 and the MSR move with the "
     "environment, learnt during commissioning (scourd(8), COMPENSATION)."},
    {"calibration",
     "Optional calibration curve for the scour depth estimate, as printed by bridge-sim "
     "calibrate for this bridge. Either no points (no depth estimate: the default) or 2..64."},
    {"mqtt", "The broker connection. Topics are <base>/status, <base>/window, <base>/alert, "
             "<base>/alerts, <base>/health and <base>/cmd/<name> (scourd(8)). As shipped, this "
             "file connects to the gateway's own mosquitto as the account scourd: TLS to "
             "127.0.0.1:8883, the password from the systemd credential mqtt-password, the "
             "broker's CA in /etc/mosquitto/certs/ca.crt (the broker's set-up is "
             "mosquitto/README.md in the documentation). The built-in default of a key left "
             "out, named in its comment where it differs, is an anonymous plain connection to "
             "localhost:1883 (a test broker)."},
    {"state", "The state directory and what is kept in it."},
    {"log", "What scourd logs."},
    {NULL, NULL},
};

const struct scd_config_key scd_config_keys[] = {
    /* [can] */
    {K_STR("can", "interface", can.interface), .flags = SCD_KF_NOSPACE, .def = "can0",
     .doc = "CAN interface the sensor nodes are on. Overridden by scourd --interface (and by the "
            "instance name of scourd@IF.service)."},
    {K_BOOL("can", "fd", can.fd), .def = "false",
     .doc = "true: the nodes send CAN FD sample frames (more samples per frame); false: classic "
            "CAN."},
    {K_NUM("can", "node_s1", SCD_KT_UINT, can.node[0], 1, 127), .def = "1", .unit = "node number",
     .doc = "Node number N of S1 (vertical, mid-span of the left span)."},
    {K_NUM("can", "node_s2", SCD_KT_UINT, can.node[1], 1, 127), .def = "2", .unit = "node number",
     .doc = "Node number of S2 (horizontal, top of the pier)."},
    {K_NUM("can", "node_s3", SCD_KT_UINT, can.node[2], 1, 127), .def = "3", .unit = "node number",
     .doc = "Node number of S3 (vertical, mid-span of the right span). The three node numbers "
            "must differ."},
    {K_NUM("can", "sample_base_id", SCD_KT_HEX, can.sample_base_id, 0, 0x7FF), .def = "0x180",
     .unit = "11-bit",
     .doc = "Sample frames of node N have the ID sample_base_id + N, which must stay within "
            "0x7FF."},
    {K_NUM("can", "status_base_id", SCD_KT_HEX, can.status_base_id, 0, 0x7FF), .def = "0x280",
     .unit = "11-bit",
     .doc = "Status frames (1 Hz: sample counter, temperature, flags) of node N have the ID "
            "status_base_id + N; the status IDs must not overlap the sample IDs."},
    {K_NUM("can", "rcvbuf_bytes", SCD_KT_U32, can.rcvbuf_bytes, 4096, 268435456), .def = "2097152",
     .unit = "bytes",
     .doc = "Socket receive buffer requested (SO_RCVBUF); large, so that a long analysis never "
            "makes the kernel drop frames."},
    {K_NUM("can", "rx_batch", SCD_KT_UINT, can.rx_batch, 1, 1024), .def = "64", .unit = "frames",
     .doc = "Frames fetched per recvmmsg() call."},
    {K_NUM("can", "node_timeout_s", SCD_KT_DOUBLE, can.node_timeout_s, 0.1, 3600), .def = "5",
     .unit = "s",
     .doc = "A node that sends nothing for this long is reported lost in the health message, "
            "and an open segment waits no longer for it."},
    {K_NUM("can", "stall_timeout_s", SCD_KT_DOUBLE, can.stall_timeout_s, 1, 86400), .def = "60",
     .unit = "s", .live = true,
     .doc = "No sample from any node for this long: the bus counts as silent. scourd says so "
            "once in the journal, in STATUS= and in the health message (\"bus\":\"silent\", "
            "bus_silent_s) until the next sample, and keeps running; the systemd watchdog is fed "
            "by the event loop whether samples arrive or not (scourd(8))."},
    {K_NUM("can", "reopen_s", SCD_KT_DOUBLE, can.reopen_s, 0.1, 3600), .def = "1", .unit = "s",
     .live = true, .doc = "Retry interval while the interface is down or gone."},

    /* [sensors] */
    SENSOR_KEYS(0, "s1", "S1"),
    SENSOR_KEYS(1, "s2", "S2"),
    SENSOR_KEYS(2, "s3", "S3"),

    /* [analysis] */
    {K_NUM("analysis", "sample_rate_hz", SCD_KT_DOUBLE, analysis.sample_rate_hz, 1, 100000),
     .def = "100", .unit = "Hz", .sets = "dsp_segment_params.fs",
     .doc = "Sample rate fs of the nodes."},
    {K_NUM("analysis", "segment_s", SCD_KT_DOUBLE, analysis.segment_s, 1, 86400), .def = "100",
     .unit = "s", .sets = "dsp_segment_params.n (segment_s * sample_rate_hz)",
     .doc = "Segment length: one estimate of f and MSR per segment. segment_s * sample_rate_hz "
            "must be a whole number of samples, at most 10000000, divisible by decimation."},
    {K_NUM("analysis", "segments_per_window", SCD_KT_UINT, analysis.segments_per_window, 1, 1000),
     .def = "10", .unit = "segments",
     .doc = "Segments per window: one verdict per window (default 10 x 100 s = 1000 s)."},
    {K_NUM("analysis", "band_low_hz", SCD_KT_DOUBLE, analysis.band_low_hz, 0, 50000),
     .flags = SCD_KF_MIN_EXCL, .def = "0.8", .unit = "Hz", .range = "0 < x < band_high_hz",
     .live = true, .sets = "dsp_segment_params.band_lo",
     .doc = "Lower edge of the band searched for the first mode."},
    {K_NUM("analysis", "band_high_hz", SCD_KT_DOUBLE, analysis.band_high_hz, 0, 50000),
     .flags = SCD_KF_MIN_EXCL, .def = "3", .unit = "Hz",
     .range = "band_low_hz < x < sample_rate_hz / decimation / 2", .live = true,
     .sets = "dsp_segment_params.band_hi", .doc = "Upper edge of the search band."},
    {K_NUM("analysis", "welch_nperseg", SCD_KT_UINT, analysis.welch_nperseg, 16, 1048576),
     .def = "2048", .unit = "samples after decimation", .range = "16..segment samples / decimation",
     .live = true, .sets = "dsp_segment_params.nperseg", .doc = "Welch block length."},
    {K_NUM("analysis", "welch_overlap", SCD_KT_DOUBLE, analysis.welch_overlap, 0, 0.95),
     .def = "0.5", .unit = "fraction of a block", .live = true,
     .sets = "dsp_segment_params.noverlap (floor(welch_overlap * welch_nperseg))",
     .doc = "Overlap of consecutive Welch blocks; in samples floor(welch_overlap * "
            "welch_nperseg)."},
    {K_NUM("analysis", "welch_nfft", SCD_KT_UINT, analysis.welch_nfft, 16, 1048576),
     .flags = SCD_KF_EVEN, .def = "8192", .unit = "samples",
     .range = "even, welch_nperseg..1048576", .live = true, .sets = "dsp_segment_params.nfft",
     .doc = "FFT length (zero padding beyond the block)."},
    {K_ENUM("analysis", "welch_window", analysis.window, window_names, window_vals), .def = "hann",
     .live = true, .sets = "dsp_segment_params.window", .doc = "Window of each Welch block."},
    {K_BOOL("analysis", "welch_detrend", analysis.welch_detrend), .def = "true", .live = true,
     .sets = "dsp_segment_params.detrend_mean",
     .doc = "Remove each block's mean (per channel) before the window: a sensor offset then "
            "leaks no power into the lowest lines."},
    {K_NUM("analysis", "decimation", SCD_KT_UINT, analysis.decimation, 1, 64), .def = "1",
     .unit = "factor", .live = true, .sets = "dsp_segment_params.decim",
     .doc = "Integer decimation, with an anti-alias filter, before the analysis (1 = off)."},
    {K_ENUM("analysis", "msr_estimator", analysis.msr_estimator, msr_names, msr_vals),
     .def = "cross", .live = true, .study = true, .sets = "dsp_segment_params.estimator",
     .doc = "MSR estimator: svd (u1(S1)/u1(S2), the first singular vector at the peak; the "
            "paper's), cross (from the cross-spectra G12/G22 around the peak, robust to "
            "uncorrelated sensor noise) or crossref (G13/G23, S3 as the reference; smallest "
            "bias at low noise, more scatter as noise grows)."},
    {K_ENUM("analysis", "msr_nodes", analysis.msr_nodes, msr_nodes_names, msr_nodes_vals),
     .def = "s1", .study = true, .sets = "scd_pipeline msr_valid",
     .doc = "The MSR that the decision tests (the window's msr_mean, its changes, the "
            "baseline, the compensation model, the calibration curve): s1 = S1/S2, the paper's; "
            "s1s3 = the geometric mean of |S1/S2| and |S3/S2| with the sign of S1/S2. The two "
            "mid-spans measure the same mode shape ratio with nearly independent noise (on the "
            "paper's bridge at SNR 20: segment scatter 2.7 % against 3.5 %; scour moves both "
            "alike), but a segment without S3's MSR is then not used, and a [calibration] "
            "curve must be of the same quantity. A change needs a rebaseline."},
    {K_NUM("analysis", "max_gap_interp_samples", SCD_KT_UINT, analysis.max_gap_interp_samples, 0,
           1000),
     .def = "4", .unit = "samples", .sets = "scd_align max_interp",
     .doc = "Gaps of at most this many samples (two lost classic frames) are interpolated "
            "linearly (0 = never); the analysis leaves out the Welch blocks that touch a longer "
            "gap or an invalid sample. Chosen by the loss study (tests/bench/DETECTION.md): up to "
            "1 lost frame in 100 the windows keep their verdicts; interpolating longer gaps biases "
            "the MSR more than leaving their blocks out."},
    {K_NUM("analysis", "min_valid_fraction", SCD_KT_DOUBLE, analysis.min_valid_fraction, 0, 1),
     .flags = SCD_KF_MIN_EXCL, .def = "0.5", .unit = "fraction", .sets = "scd_align min_valid",
     .doc = "Fraction of a segment's samples that must be valid (received, or interpolated) for "
            "the segment to be analysed; the analysis then needs half of its Welch blocks free of "
            "gaps to give an estimate."},
    {K_NUM("analysis", "late_horizon_samples", SCD_KT_UINT, analysis.late_horizon_samples, 0, 1000),
     .def = "200", .unit = "samples", .sets = "drv_seq_params.late_horizon, scd_align hold",
     .doc = "A sample frame that arrives after later frames of its node (reordered on the way) is "
            "still used when it is at most this many samples behind; each segment is closed this "
            "many samples after its end, so that such a frame finds it open (0 = late frames are "
            "dropped)."},

    /* [decision] */
    {K_NUM("decision", "baseline_windows", SCD_KT_UINT, decision.baseline_windows, 1, 1000),
     .def = "5", .unit = "windows", .live = true, .study = true,
     .sets = "scd_decision_params.baseline_windows",
     .doc = "Valid windows pooled into the commissioning baseline."},
    {K_NUM("decision", "current_windows", SCD_KT_UINT, decision.current_windows, 1, 16), .def = "2",
     .unit = "windows", .live = true, .study = true, .sets = "scd_decision_params.pool_windows",
     .doc = "Latest valid windows pooled and tested together against the baseline."},
    {K_ENUM("decision", "test", decision.test, test_names, test_vals), .def = "ttest", .live = true,
     .study = true, .sets = "scd_decision_params.test",
     .doc = "Significance test of a change: ksigma (the paper's rule: the change exceeds k "
            "standard errors of the difference of the means) or ttest (two-sample Welch t-test "
            "at level alpha)."},
    {K_NUM("decision", "k", SCD_KT_DOUBLE, decision.k, 0, 100), .flags = SCD_KF_MIN_EXCL,
     .def = "2.576", .unit = "standard errors", .live = true, .study = true,
     .sets = "scd_decision_params.k", .doc = "Threshold of ksigma; 2.576 matches alpha = 0.01."},
    {K_NUM("decision", "alpha", SCD_KT_DOUBLE, decision.alpha, 0, 0.5), .flags = SCD_KF_MIN_EXCL,
     .def = "0.01", .unit = "probability", .live = true, .study = true,
     .sets = "scd_decision_params.alpha", .doc = "Two-sided significance level of ttest."},
    {K_NUM("decision", "min_rel_change_f", SCD_KT_DOUBLE, decision.min_rel_change_f, 0, 1),
     .flags = SCD_KF_MAX_EXCL, .def = "0.005", .unit = "fraction", .live = true, .study = true,
     .sets = "scd_decision_params.min_rel_f",
     .doc = "A significant change of the frequency counts only if |change / baseline| is at "
            "least this (0.005 = 0.5 %)."},
    {K_NUM("decision", "min_rel_change_msr", SCD_KT_DOUBLE, decision.min_rel_change_msr, 0, 1),
     .flags = SCD_KF_MAX_EXCL, .def = "0.015", .unit = "fraction", .live = true, .study = true,
     .sets = "scd_decision_params.min_rel_msr", .doc = "The same for the MSR (0.015 = 1.5 %)."},
    {K_NUM("decision", "raise_windows", SCD_KT_UINT, decision.raise_windows, 1, 1000), .def = "2",
     .unit = "windows", .live = true, .study = true, .sets = "scd_decision_params.raise_windows",
     .doc = "Consecutive agreeing windows needed to raise an alert (the scour alert and the "
            "info alerts warming and cooling; the warning alerts: raise_windows_warning)."},
    {K_NUM("decision", "raise_windows_warning", SCD_KT_UINT, decision.raise_windows_warning, 1,
           1000),
     .def = "3", .unit = "windows", .live = true, .study = true,
     .sets = "scd_decision_params.raise_windows_warning",
     .doc = "Consecutive agreeing windows needed to raise a warning alert (indeterminate, "
            "refilling). Chosen by the weather study (tests/bench/DETECTION.md): with 2, the "
            "about 1 % of healthy windows that a test at alpha = 0.01 makes indeterminate "
            "raise 2.75 warnings a bridge-month with node temperatures (output-only: 3.45 a "
            "bridge-week); with 3, 0.25 (0.46 a bridge-week), and the scour alert, which keeps "
            "raise_windows, is not delayed."},
    {K_NUM("decision", "clear_windows", SCD_KT_UINT, decision.clear_windows, 1, 1000), .def = "3",
     .unit = "windows", .live = true, .study = true, .sets = "scd_decision_params.clear_windows",
     .doc = "Consecutive windows of another class needed to clear it."},
    {K_NUM("decision", "min_window_segments", SCD_KT_UINT, decision.min_window_segments, 2, 1000),
     .def = "6", .unit = "segments", .range = "2..segments_per_window", .live = true, .study = true,
     .sets = "scd_decision_params.min_valid_segments",
     .doc = "A window with fewer valid segments gives no verdict (class invalid)."},

    /* [compensation] */
    {K_ENUM("compensation", "mode", compensation.mode, comp_names, comp_vals), .def = "auto",
     .live = true, .sets = "scd_decision_params.comp.mode",
     .doc = "off: the verdict compares every window with the commissioning baseline as it is. "
            "covariates: a model of f1 and the MSR on the nodes' air temperatures (smoothed "
            "with the three time constants below) is learnt during commissioning and the "
            "verdict tests what it does not explain. output-only: the same with f2 and f3 of "
            "the deck (bands below) in place of temperatures, for nodes that report none. auto: "
            "covariates when the trusted node temperatures span min_span_c during training, "
            "else output-only. Until the model is trained the verdict is that of off, and the "
            "window message says training. A change of this key, training_h or a time constant "
            "on SIGHUP restarts the training from the next window (logged): the verdicts are "
            "uncompensated until it is retrained, and the new model's reference is the bridge "
            "as it is then."},
    {K_NUM("compensation", "training_h", SCD_KT_DOUBLE, compensation.training_h, 1, 500),
     .def = "48", .study = true, .unit = "h", .live = true,
     .sets = "scd_decision_params.comp.train_windows",
     .doc = "Commissioning time that trains the model (whole windows, rounded up); it must span "
            "the temperatures the bridge will see: a window outside the training range gets no "
            "verdict (outside_training_range) until a rebaseline retrains over a wider range."},
    {K_NUM("compensation", "tau_fast_h", SCD_KT_DOUBLE, compensation.tau_fast_h, 0, 240),
     .def = "0", .unit = "h", .live = true, .sets = "scd_decision_params.comp.tau_s[0]",
     .doc = "Time constant of the first low-pass filter of each node's temperature (0 = the "
            "temperature itself)."},
    {K_NUM("compensation", "tau_mid_h", SCD_KT_DOUBLE, compensation.tau_mid_h, 0, 240), .def = "3",
     .unit = "h", .live = true, .sets = "scd_decision_params.comp.tau_s[1]",
     .doc = "The second filter (the deck's lag behind the air)."},
    {K_NUM("compensation", "tau_slow_h", SCD_KT_DOUBLE, compensation.tau_slow_h, 0, 240),
     .def = "12", .unit = "h", .live = true, .sets = "scd_decision_params.comp.tau_s[2]",
     .doc = "The third filter (the pier's lag)."},
    {K_NUM("compensation", "min_windows_per_param", SCD_KT_UINT, compensation.min_windows_per_param,
           1, 100),
     .def = "5", .unit = "windows", .sets = "scd_decision_params.comp.min_per_param",
     .doc = "Overfitting guard: the model is fitted only with at least this many training "
            "windows per coefficient."},
    {K_NUM("compensation", "min_span_c", SCD_KT_DOUBLE, compensation.min_span_c, 0, 50), .def = "3",
     .unit = "degC", .sets = "scd_decision_params.comp.min_span_c",
     .doc = "A node's temperature is a covariate only if it spanned at least this during "
            "training."},
    {K_NUM("compensation", "ridge", SCD_KT_DOUBLE, compensation.ridge, 0, 10), .def = "0.01",
     .study = true, .unit = "fraction", .sets = "scd_decision_params.comp.ridge",
     .doc = "Ridge penalty on the coefficients of the standardised covariates, as a fraction "
            "of the training windows (deck nodes and filters are nearly collinear)."},
    {K_NUM("compensation", "range_margin_c", SCD_KT_DOUBLE, compensation.range_margin_c, 0, 20),
     .def = "2", .study = true, .unit = "degC", .live = true,
     .sets = "scd_decision_params.comp.range_margin_c",
     .doc = "A window whose covariate lies more than this outside its training range gets no "
            "verdict."},
    {K_NUM("compensation", "range_margin_rel", SCD_KT_DOUBLE, compensation.range_margin_rel, 0,
           0.5),
     .def = "0.01", .unit = "fraction", .live = true, .study = true,
     .sets = "scd_decision_params.comp.range_margin_rel",
     .doc = "The same for f2 and f3 in output-only mode (0.01 = 1 %)."},
    {K_NUM("compensation", "temp_min_c", SCD_KT_DOUBLE, compensation.temp_min_c, -100, 100),
     .def = "-50", .unit = "degC", .range = "-100 <= x < temp_max_c", .live = true,
     .sets = "scd_decision_params.comp.temp_min_c",
     .doc = "A node temperature below this is absurd: flagged in health and not used."},
    {K_NUM("compensation", "temp_max_c", SCD_KT_DOUBLE, compensation.temp_max_c, -100, 100),
     .def = "80", .unit = "degC", .live = true, .sets = "scd_decision_params.comp.temp_max_c",
     .doc = "A node temperature above this is absurd."},
    {K_NUM("compensation", "stuck_windows", SCD_KT_UINT, compensation.stuck_windows, 2, 10000),
     .def = "22", .unit = "windows", .live = true, .sets = "scd_decision_params.comp.stuck_windows",
     .doc = "A node temperature that moved at most stuck_tol_c over this many consecutive "
            "windows (22 of 1000 s: about 6 h) is stuck: flagged in health and not used."},
    {K_NUM("compensation", "stuck_tol_c", SCD_KT_DOUBLE, compensation.stuck_tol_c, 0, 1),
     .def = "0.005", .unit = "degC", .live = true, .sets = "scd_decision_params.comp.stuck_tol_c",
     .doc = "See stuck_windows (the status frames carry 0.01 degC steps)."},
    {K_NUM("compensation", "max_leverage_ratio", SCD_KT_DOUBLE, compensation.max_leverage_ratio, 0,
           1e6),
     .def = "3", .study = true, .unit = "factor", .live = true,
     .sets = "scd_decision_params.comp.max_leverage_ratio",
     .doc = "Joint range check: a window whose covariates are each within their training range "
            "but whose combination is not (its leverage in the fitted model more than this "
            "many times the largest leverage of a training window: e.g. a change of the daily "
            "mean after a training on a repeating daily cycle) gets no verdict "
            "(outside_training_range). 0 = no joint check."},
    {K_NUM("compensation", "daily_mean_h", SCD_KT_DOUBLE, compensation.daily_mean_h, 0, 100),
     .def = "24", .study = true, .unit = "h", .range = "0..100 (at most 512 windows)",
     .sets = "scd_decision_params.comp.mean_windows",
     .doc = "Daily-mean range check: the mean of each input of the model (a node's air "
            "temperature, or f2 and f3) over this time before the window must lie within the "
            "training's range of that mean (with range_margin_c, range_margin_rel), else the "
            "window gets no verdict (outside_training_range): 48 h of training rarely show how "
            "the bridge answers a change of the daily mean. 0 = no check."},
    {K_NUM("compensation", "learning_h", SCD_KT_DOUBLE, compensation.learning_h, 0, 2000),
     .def = "336", .study = true, .unit = "h", .sets = "scd_decision_params.comp.learn_windows",
     .doc = "After the first fit the model goes on learning for this time from the start of "
            "training: every window without a sign of scour (no scour verdict, masking flag or "
            "scour alert, active or building up) joins the training, and the model is refitted "
            "every refit_h. 0 = the first fit is the model."},
    {K_BOOL("compensation", "learn_new_weather", compensation.learn_new_weather), .def = "true",
     .study = true, .sets = "scd_decision_params.comp.learn_outside",
     .doc = "After learning_h, windows outside the training range (new weather: a season, a "
            "hot spell) still join the training under the same condition, so that verdicts "
            "come back after the next refit instead of waiting for a rebaseline. The cost: "
            "scour that begins while every window is outside the range is learnt as weather."},
    {K_NUM("compensation", "refit_h", SCD_KT_DOUBLE, compensation.refit_h, 0.1, 2000), .def = "24",
     .study = true, .unit = "h", .sets = "scd_decision_params.comp.refit_windows",
     .doc = "At most one refit of the model per this time, when windows joined the training "
            "since the last one."},
    {K_NUM("compensation", "f2_band_low_hz", SCD_KT_DOUBLE, compensation.f2_band_low_hz, 0, 1000),
     .flags = SCD_KF_MIN_EXCL, .def = "4.6", .unit = "Hz", .range = "0 < x < f2_band_high_hz",
     .sets = "the pipeline's f2 peak search",
     .doc = "Band of the second mode (the deck's first vertical mode, 5.60 Hz on the standard "
            "bridge by bridge-sim modes), searched in each segment's spectrum for f2."},
    {K_NUM("compensation", "f2_band_high_hz", SCD_KT_DOUBLE, compensation.f2_band_high_hz, 0, 1000),
     .flags = SCD_KF_MIN_EXCL, .def = "6.6", .unit = "Hz", .range = "f2_band_low_hz < x <= 1000",
     .sets = "the pipeline's f2 peak search",
     .doc = "Upper end of the f2 band. A band above sample_rate_hz/decimation/2 is not searched "
            "(no f2: auto then uses the temperatures only); with mode output-only that is an "
            "error."},
    {K_NUM("compensation", "f3_band_low_hz", SCD_KT_DOUBLE, compensation.f3_band_low_hz, 0, 1000),
     .flags = SCD_KF_MIN_EXCL, .def = "6.6", .unit = "Hz", .range = "0 < x < f3_band_high_hz",
     .sets = "the pipeline's f3 peak search",
     .doc = "Band of the third mode (7.70 Hz on the standard bridge)."},
    {K_NUM("compensation", "f3_band_high_hz", SCD_KT_DOUBLE, compensation.f3_band_high_hz, 0, 1000),
     .flags = SCD_KF_MIN_EXCL, .def = "9", .unit = "Hz", .range = "f3_band_low_hz < x <= 1000",
     .sets = "the pipeline's f3 peak search", .doc = "Upper end of the f3 band (as f2's)."},

    /* [calibration] */
    {.section = "calibration",
     .name = "point",
     .type = SCD_KT_CAL,
     .off = OFF(calibration),
     .live = true,
     .sets = "scd_decision_params.cal_*",
     .doc = "One line per depth: depth_m, msr, f_hz. Scour depth at the pier in m (the first "
            "point at 0, then strictly increasing, at most 100), the MSR at that depth (nonzero, "
            "|x| <= 1000) and the first natural frequency in Hz (0 < x <= 1000); MSR and "
            "frequency each strictly monotone over the curve. Example: point = 0, 0.095, 1.425 "
            "(scourd.conf(5), EXAMPLES, has a whole curve). A curve of a fitted bridge "
            "(bridge-sim calibrate --bridge FITTED) has two more values per point, sd_rel_msr "
            "and sd_rel_f (0 <= x <= 1): the standard deviations of the relative changes "
            "msr/msr_0 - 1 and f/f_0 - 1 at that depth from the fit; every point has them or "
            "none does. With them the depth is reported as a 95 % interval (model band and "
            "the measurement's own scatter)."},

    /* [mqtt] */
    {K_STR("mqtt", "host", mqtt.host), .flags = SCD_KF_NOSPACE, .def = "localhost",
     .shipped = "127.0.0.1", .sets = "scd_mqtt_params.host",
     .doc = "Broker host name or address. A name is looked up in a thread of its own, so a DNS "
            "server that does not answer never stalls the CAN input; a lookup that fails or "
            "takes longer than 30 s counts as a failed connection attempt (logged with the "
            "resolver's reason) and is retried with the backoff."},
    {K_NUM("mqtt", "port", SCD_KT_UINT, mqtt.port, 1, 65535), .def = "1883", .unit = "TCP port",
     .shipped = "8883", .sets = "scd_mqtt_params.port", .doc = "Broker port."},
    {.section = "mqtt",
     .name = "bridge_id",
     .type = SCD_KT_STR,
     .off = OFF(mqtt.bridge_id),
     .size = SCD_MQTT_BRIDGE_ID_MAX + 1,
     .flags = SCD_KF_IDENT,
     .def = "bridge1",
     .sets = "scd_mqtt_params.bridge_id",
     .doc = "Identifies this bridge in topics, messages and the journal. Each daemon needs its "
            "own."},
    {K_STR("mqtt", "base_topic", mqtt.base_topic), .flags = SCD_KF_TOPIC | SCD_KF_DERIVED,
     .def = "", .sets = "scd_mqtt_params.base_topic",
     .doc = "Topic base; empty means " SCD_MQTT_TOPIC_PREFIX "/<bridge_id>. scourd "
            "--check-config prints the effective topic."},
    {K_STR("mqtt", "client_id", mqtt.client_id), .flags = SCD_KF_IDENT | SCD_KF_DERIVED, .def = "",
     .sets = "scd_mqtt_params.client_id",
     .doc = "Fixed client id of the persistent session (clean session off); empty "
            "means " SCD_MQTT_CLIENT_PREFIX "<bridge_id>. Two clients with one id would keep "
            "disconnecting each other."},
    {K_NUM("mqtt", "keepalive_s", SCD_KT_UINT, mqtt.keepalive_s, 5, 3600), .def = "60", .unit = "s",
     .sets = "scd_mqtt_params.keepalive_s", .doc = "MQTT keepalive interval."},
    {K_NUM("mqtt", "qos", SCD_KT_UINT, mqtt.qos, 0, 2), .def = "1", .sets = "scd_mqtt_params.qos",
     .doc = "QoS of the window and alert messages."},
    {K_STR("mqtt", "username", mqtt.username), .flags = SCD_KF_EMPTY_OK, .def = "",
     .shipped = "scourd", .sets = "scd_mqtt_params.username",
     .doc = "Broker account (empty = none)."},
    {K_STR("mqtt", "password_file", mqtt.password_file), .flags = SCD_KF_EMPTY_OK, .def = "",
     .shipped = "mqtt-password", .sets = "scd_mqtt_params.password_file",
     .doc = "File whose first line is the password (readable by scourd only); needs username. "
            "Either an absolute path, or the name of a systemd credential ([A-Za-z0-9_.-], not "
            "starting with a dot) that scourd reads from $CREDENTIALS_DIRECTORY: the shipped "
            "units load the credential mqtt-password from /etc/scourd/mqtt.password "
            "(/etc/scourd/IF.mqtt.password for scourd@IF.service), so password_file = "
            "mqtt-password and that file (mode 0600, owner root) are all a password needs. A "
            "relative path is refused. The password itself is never written in this file: a "
            "password key is refused."},
    {K_BOOL("mqtt", "tls", mqtt.tls), .def = "false", .shipped = "true",
     .sets = "scd_mqtt_params.tls",
     .doc = "TLS to the broker (the peer certificate is always verified); needs tls_ca_file."},
    {K_STR("mqtt", "tls_ca_file", mqtt.tls_ca_file), .flags = SCD_KF_EMPTY_OK, .def = "",
     .shipped = "/etc/mosquitto/certs/ca.crt", .sets = "scd_mqtt_params.tls_ca_file",
     .doc = "CA certificate (PEM); ignored while tls is false."},
    {K_STR("mqtt", "tls_cert_file", mqtt.tls_cert_file), .flags = SCD_KF_EMPTY_OK, .def = "",
     .sets = "scd_mqtt_params.tls_cert_file",
     .doc = "Client certificate (PEM); needs tls_key_file."},
    {K_STR("mqtt", "tls_key_file", mqtt.tls_key_file), .flags = SCD_KF_EMPTY_OK, .def = "",
     .sets = "scd_mqtt_params.tls_key_file", .doc = "Client key (PEM); needs tls_cert_file."},
    {K_NUM("mqtt", "reconnect_min_s", SCD_KT_UINT, mqtt.reconnect_min_s, 1, 3600), .def = "1",
     .unit = "s", .range = "1..reconnect_max_s", .sets = "scd_mqtt_params.reconnect_min_s",
     .doc = "First reconnect delay; it doubles after each failed attempt."},
    {K_NUM("mqtt", "reconnect_max_s", SCD_KT_UINT, mqtt.reconnect_max_s, 1, 3600), .def = "60",
     .unit = "s", .range = "reconnect_min_s..3600", .sets = "scd_mqtt_params.reconnect_max_s",
     .doc = "Longest reconnect delay."},
    {K_NUM("mqtt", "health_interval_s", SCD_KT_UINT, mqtt.health_interval_s, 1, 86400), .def = "60",
     .unit = "s", .live = true, .doc = "Period of the retained health message."},
    {K_ENUM("mqtt", "commands", mqtt.commands, commands_names, commands_vals),
     .def = "authenticated", .live = true,
     .doc = "When scourd acts on the commands it receives on <base>/cmd/<name>. MQTT does not tell "
            "a subscriber who published a message, so only the broker can keep commands to the "
            "operator: its login and ACL (etc/mosquitto/: only the operator account writes "
            "cmd/#). authenticated: only while scourd itself logs in with username and "
            "password_file over tls, the connection such a broker needs; otherwise every "
            "command is refused, as against a broker that lets any local user publish. always: "
            "whatever the connection (the broker's ACL must then keep cmd/# to the operator). "
            "never: no command. A command acted on counts as accepted in the health message; a "
            "refused, unknown or rate-limited one as rejected. Rate limit: at most 10 commands "
            "at once and 10 a minute, and one rebaseline every 10 minutes."},
    {K_STR("mqtt", "ha_discovery_prefix", mqtt.ha_discovery_prefix),
     .flags = SCD_KF_EMPTY_OK | SCD_KF_TOPIC, .def = "",
     .sets = "scd_mqtt_params.ha_discovery_prefix",
     .doc = "Home Assistant MQTT discovery: empty (the default) publishes none; a prefix "
            "(Home Assistant's is homeassistant) publishes, retained after each connection, "
            "the configuration of a device for this bridge with three entities read from the "
            "topics above: Status (status, online/offline), Latest class (window, its class) "
            "and Active alerts (alerts, max_severity, the document as attributes). The "
            "broker's ACL must let scourd write <prefix>/+/<bridge_id>/# "
            "(etc/dashboards/README.md)."},

    /* [state] */
    {K_STR("state", "directory", state.directory), .def = "/var/lib/scourd",
     .doc = "State directory: decision state, window history, outbox; used only if it exists "
            "and is writable: scourd does not create it; systemd does, from the unit's "
            "StateDirectory=. A replay does not use this default (or a directory below it), "
            "which is the service's: without --state-dir it keeps its state in a temporary "
            "directory (scourd(8), STATE DIRECTORY). Overridden by $STATE_DIRECTORY (systemd) "
            "and by scourd --state-dir."},
    {K_NUM("state", "history_max", SCD_KT_UINT, state.history_max, 1, 10000000), .def = "100000",
     .unit = "lines", .sets = "scd_state_params.history_max",
     .doc = "Window history lines kept (100000 windows of 1000 s are about 3 years); the file is "
            "rotated once to history.jsonl.1 when full."},
    {K_NUM("state", "outbox_max_bytes", SCD_KT_U64, state.outbox_max_bytes, 4096, 1073741824),
     .def = "16777216", .unit = "bytes", .sets = "scd_outbox_params.max_bytes",
     .doc = "Largest outbox of unsent messages (16 MiB are about 6 months of windows); when "
            "full, the oldest are dropped and counted."},
    {K_NUM("state", "pending_max_bytes", SCD_KT_U64, state.pending_max_bytes, 4096, 1073741824),
     .def = "1048576", .unit = "bytes",
     .sets = "scd_outbox_params.mem_max_bytes, scd_state_params.mem_max_bytes",
     .doc = "Results kept in memory while the disk refuses them (full or unwritable), for the "
            "outbox and again for the history (1 MiB are about 700 windows, a week and more); "
            "retried every 5 s; beyond it the oldest are dropped and counted (health.disk)."},

    /* [log] */
    {K_ENUM("log", "level", log.level, log_names, log_vals), .def = "info", .live = true,
     .doc = "Least important message logged."},
};

const size_t scd_config_nkeys = sizeof(scd_config_keys) / sizeof(scd_config_keys[0]);
