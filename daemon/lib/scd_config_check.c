/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* scd_config_check: the whole-config check (every key's range, the calibration curve and the
 * constraints between keys). */
#include <errno.h>
#include <math.h>
#include <string.h>

#include "daemon/lib/scd_config_keys.h"

/* Maximum samples per segment: a segment of 3 channels in doubles stays under 240 MB. */
#define SEGMENT_SAMPLES_MAX 10000000.0

static unsigned key_line(const struct scd_config_msg *m, const char *section, const char *name)
{
    int i = scd_config_key_find(section, name);
    if (!m->key_lines || i < 0)
        return 0;
    return m->key_lines[i];
}

/* The line of key, or of the key whose value made key wrong (alt), or 0. */
static unsigned blame(const struct scd_config_msg *m, const char *section, const char *key,
                      const char *alt)
{
    unsigned l = key_line(m, section, key);
    if (!l && alt)
        l = key_line(m, section, alt);
    return l;
}

/* [mqtt] password_file: an absolute path, or the name of a systemd credential (the program
 * reads it from $CREDENTIALS_DIRECTORY): [A-Za-z0-9_.-], not starting with '.'. */
static bool password_file_ok(const char *v)
{
    if (v[0] == '/')
        return true;
    if (v[0] == '.')
        return false;
    for (const char *p = v; *p; p++)
        if (!((*p >= 'a' && *p <= 'z') || (*p >= 'A' && *p <= 'Z') || (*p >= '0' && *p <= '9') ||
              *p == '_' || *p == '.' || *p == '-'))
            return false;
    return true;
}

static int sgn(double x)
{
    return (x > 0) - (x < 0);
}

int scd_config_check_cal_point(const struct scd_config *cfg, size_t i,
                               const struct scd_config_msg *m, unsigned line)
{
    const struct scd_config_cal_point *p = cfg->calibration.point;
    char a[32], b[32];
    const char *s = "calibration", *k = "point";

    if (!isfinite(p[i].depth_m) || !isfinite(p[i].msr) || !isfinite(p[i].f_hz) ||
        !isfinite(p[i].sd_rel_msr) || !isfinite(p[i].sd_rel_f))
        return scd_config_fail(m, line, s, k, "value is not a finite number");
    if (!(p[i].sd_rel_msr >= 0 && p[i].sd_rel_msr <= 1 && p[i].sd_rel_f >= 0 && p[i].sd_rel_f <= 1))
        return scd_config_fail(m, line, s, k,
                               "sd_rel_msr %s, sd_rel_f %s out of range "
                               "(0 <= x <= 1)",
                               scd_config_fmt_double(a, p[i].sd_rel_msr),
                               scd_config_fmt_double(b, p[i].sd_rel_f));
    if (i == 0 && p[i].depth_m != 0)
        return scd_config_fail(m, line, s, k, "depth %s: the first point must be at depth 0",
                               scd_config_fmt_double(a, p[i].depth_m));
    if (i > 0 && !(p[i].depth_m > p[i - 1].depth_m))
        return scd_config_fail(m, line, s, k, "depth %s not above the previous point's %s",
                               scd_config_fmt_double(a, p[i].depth_m),
                               scd_config_fmt_double(b, p[i - 1].depth_m));
    if (p[i].depth_m > 100)
        return scd_config_fail(m, line, s, k, "depth %s out of range (0 <= x <= 100)",
                               scd_config_fmt_double(a, p[i].depth_m));
    if (!(p[i].msr != 0 && fabs(p[i].msr) <= 1000))
        return scd_config_fail(m, line, s, k, "msr %s out of range (0 < |x| <= 1000)",
                               scd_config_fmt_double(a, p[i].msr));
    if (!(p[i].f_hz > 0 && p[i].f_hz <= 1000))
        return scd_config_fail(m, line, s, k, "f_hz %s out of range (0 < x <= 1000)",
                               scd_config_fmt_double(a, p[i].f_hz));
    /* The depth estimate inverts the curve: MSR and f must each be strictly monotone. */
    if (i > 0) {
        int dm = sgn(p[i].msr - p[i - 1].msr), df = sgn(p[i].f_hz - p[i - 1].f_hz);
        int dm1 = sgn(p[1].msr - p[0].msr), df1 = sgn(p[1].f_hz - p[0].f_hz);
        if (dm == 0 || dm != dm1)
            return scd_config_fail(m, line, s, k, "msr %s breaks the strictly monotone curve",
                                   scd_config_fmt_double(a, p[i].msr));
        if (df == 0 || df != df1)
            return scd_config_fail(m, line, s, k, "f_hz %s breaks the strictly monotone curve",
                                   scd_config_fmt_double(a, p[i].f_hz));
    }
    return 0;
}

static int check_can(const struct scd_config *cfg, const struct scd_config_msg *m)
{
    static const char *const node_key[SCD_CONFIG_NSENSORS] = {"node_s1", "node_s2", "node_s3"};
    unsigned maxnode = 0;
    for (size_t i = 0; i < SCD_CONFIG_NSENSORS; i++) {
        for (size_t j = 0; j < i; j++)
            if (cfg->can.node[i] == cfg->can.node[j])
                return scd_config_fail(m, blame(m, "can", node_key[i], node_key[j]), "can",
                                       node_key[i], "value %u already used by %s", cfg->can.node[i],
                                       node_key[j]);
        if (cfg->can.node[i] > maxnode)
            maxnode = cfg->can.node[i];
    }
    static const char *const base_key[2] = {"sample_base_id", "status_base_id"};
    uint32_t base[2] = {cfg->can.sample_base_id, cfg->can.status_base_id};
    for (size_t b = 0; b < 2; b++)
        if (base[b] + maxnode > 0x7FF)
            return scd_config_fail(m, key_line(m, "can", base_key[b]), "can", base_key[b],
                                   "value 0x%03X + node %u = 0x%03X exceeds the 11-bit ID 0x7FF",
                                   (unsigned)base[b], maxnode, (unsigned)(base[b] + maxnode));
    for (size_t i = 0; i < SCD_CONFIG_NSENSORS; i++)
        for (size_t j = 0; j < SCD_CONFIG_NSENSORS; j++)
            if (base[1] + cfg->can.node[i] == base[0] + cfg->can.node[j])
                return scd_config_fail(m, blame(m, "can", base_key[1], base_key[0]), "can",
                                       base_key[1],
                                       "value 0x%03X: status ID 0x%03X of %s is the sample ID "
                                       "of %s",
                                       (unsigned)base[1], (unsigned)(base[1] + cfg->can.node[i]),
                                       node_key[i], node_key[j]);
    return 0;
}

static int check_analysis(const struct scd_config *cfg, const struct scd_config_msg *m)
{
    const char *s = "analysis";
    char a[32], b[32];
    double fs = cfg->analysis.sample_rate_hz;
    double nseg = cfg->analysis.segment_s * fs;
    unsigned dec = cfg->analysis.decimation;

    if (nseg > SEGMENT_SAMPLES_MAX)
        return scd_config_fail(m, blame(m, s, "segment_s", "sample_rate_hz"), s, "segment_s",
                               "value %s out of range (segment_s * sample_rate_hz <= %.0f "
                               "samples)",
                               scd_config_fmt_double(a, cfg->analysis.segment_s),
                               SEGMENT_SAMPLES_MAX);
    if (fabs(nseg - round(nseg)) > 1e-6 * nseg)
        return scd_config_fail(m, blame(m, s, "segment_s", "sample_rate_hz"), s, "segment_s",
                               "value %s is not a whole number of samples at sample_rate_hz = %s",
                               scd_config_fmt_double(a, cfg->analysis.segment_s),
                               scd_config_fmt_double(b, fs));
    unsigned n = (unsigned)round(nseg);
    if (n % dec != 0)
        return scd_config_fail(m, blame(m, s, "decimation", "segment_s"), s, "decimation",
                               "value %u does not divide the %u samples of a segment", dec, n);
    double nyq = fs / dec / 2;
    if (!(cfg->analysis.band_low_hz < cfg->analysis.band_high_hz))
        return scd_config_fail(m, blame(m, s, "band_low_hz", "band_high_hz"), s, "band_low_hz",
                               "value %s out of range (0 < x < band_high_hz = %s)",
                               scd_config_fmt_double(a, cfg->analysis.band_low_hz),
                               scd_config_fmt_double(b, cfg->analysis.band_high_hz));
    if (!(cfg->analysis.band_high_hz < nyq))
        return scd_config_fail(
            m, blame(m, s, "band_high_hz", dec > 1 ? "decimation" : "sample_rate_hz"), s,
            "band_high_hz", "value %s out of range (band_low_hz < x < %s = %s)",
            scd_config_fmt_double(a, cfg->analysis.band_high_hz),
            dec > 1 ? "sample_rate_hz/decimation/2" : "sample_rate_hz/2",
            scd_config_fmt_double(b, nyq));
    if (cfg->analysis.welch_nperseg > n / dec) {
        if (dec > 1)
            return scd_config_fail(m, blame(m, s, "welch_nperseg", "decimation"), s,
                                   "welch_nperseg",
                                   "value %u out of range (16 <= x <= segment samples / "
                                   "decimation = %u)",
                                   cfg->analysis.welch_nperseg, n / dec);
        return scd_config_fail(m, blame(m, s, "welch_nperseg", "segment_s"), s, "welch_nperseg",
                               "value %u out of range (16 <= x <= segment samples = %u)",
                               cfg->analysis.welch_nperseg, n);
    }
    if (cfg->analysis.welch_nfft < cfg->analysis.welch_nperseg)
        return scd_config_fail(m, blame(m, s, "welch_nfft", "welch_nperseg"), s, "welch_nfft",
                               "value %u out of range (welch_nperseg = %u <= x <= 1048576)",
                               cfg->analysis.welch_nfft, cfg->analysis.welch_nperseg);
    return 0;
}

static int check_decision(const struct scd_config *cfg, const struct scd_config_msg *m)
{
    if (cfg->decision.min_window_segments > cfg->analysis.segments_per_window) {
        unsigned l = key_line(m, "decision", "min_window_segments");
        if (!l)
            l = key_line(m, "analysis", "segments_per_window");
        return scd_config_fail(m, l, "decision", "min_window_segments",
                               "value %u out of range (2 <= x <= segments_per_window = %u)",
                               cfg->decision.min_window_segments,
                               cfg->analysis.segments_per_window);
    }
    return 0;
}

static int check_mqtt(const struct scd_config *cfg, const struct scd_config_msg *m)
{
    const char *s = "mqtt";
    if (cfg->mqtt.reconnect_max_s < cfg->mqtt.reconnect_min_s)
        return scd_config_fail(m, blame(m, s, "reconnect_max_s", "reconnect_min_s"), s,
                               "reconnect_max_s",
                               "value %u out of range (reconnect_min_s = %u <= x <= 3600)",
                               cfg->mqtt.reconnect_max_s, cfg->mqtt.reconnect_min_s);
    if (cfg->mqtt.tls && !cfg->mqtt.tls_ca_file[0])
        return scd_config_fail(m, key_line(m, s, "tls"), s, "tls", "true needs tls_ca_file");
    if (cfg->mqtt.tls_cert_file[0] && !cfg->mqtt.tls_key_file[0])
        return scd_config_fail(m, key_line(m, s, "tls_cert_file"), s, "tls_cert_file",
                               "needs tls_key_file");
    if (cfg->mqtt.tls_key_file[0] && !cfg->mqtt.tls_cert_file[0])
        return scd_config_fail(m, key_line(m, s, "tls_key_file"), s, "tls_key_file",
                               "needs tls_cert_file");
    if (cfg->mqtt.password_file[0] && !cfg->mqtt.username[0])
        return scd_config_fail(m, key_line(m, s, "password_file"), s, "password_file",
                               "needs username");
    if (cfg->mqtt.password_file[0] && !password_file_ok(cfg->mqtt.password_file))
        return scd_config_fail(m, key_line(m, s, "password_file"), s, "password_file",
                               "'%s' is neither an absolute path nor a credential name "
                               "([A-Za-z0-9_.-], not starting with '.')",
                               cfg->mqtt.password_file);
    return 0;
}

/* [compensation]: temperature limits in order, f2/f3 bands ordered, and below Nyquist when
 * mode output-only needs them (otherwise a band above it only means no f2 / f3: a record at a
 * low rate, scour-analyze --csv at 10 Hz). */
static int check_compensation(const struct scd_config *cfg, const struct scd_config_msg *m)
{
    const char *s = "compensation";
    char a[32], b[32];
    if (!(cfg->compensation.temp_min_c < cfg->compensation.temp_max_c))
        return scd_config_fail(m, blame(m, s, "temp_min_c", "temp_max_c"), s, "temp_min_c",
                               "value %s out of range (-100 <= x < temp_max_c = %s)",
                               scd_config_fmt_double(a, cfg->compensation.temp_min_c),
                               scd_config_fmt_double(b, cfg->compensation.temp_max_c));
    double nyq = cfg->analysis.sample_rate_hz / cfg->analysis.decimation / 2;
    const double lo[2] = {cfg->compensation.f2_band_low_hz, cfg->compensation.f3_band_low_hz};
    const double hi[2] = {cfg->compensation.f2_band_high_hz, cfg->compensation.f3_band_high_hz};
    static const char *const klo[2] = {"f2_band_low_hz", "f3_band_low_hz"};
    static const char *const khi[2] = {"f2_band_high_hz", "f3_band_high_hz"};
    for (int i = 0; i < 2; i++) {
        if (!(lo[i] < hi[i]))
            return scd_config_fail(m, blame(m, s, klo[i], khi[i]), s, klo[i],
                                   "value %s out of range (0 < x < %s = %s)",
                                   scd_config_fmt_double(a, lo[i]), khi[i],
                                   scd_config_fmt_double(b, hi[i]));
        if (cfg->compensation.mode == SCD_CFG_COMP_OUTPUT_ONLY && !(hi[i] < nyq))
            return scd_config_fail(
                m, blame(m, s, khi[i], khi[i]), s, khi[i],
                "value %s out of range (x < sample_rate_hz/decimation/2 = %s with "
                "mode output-only)",
                scd_config_fmt_double(a, hi[i]), scd_config_fmt_double(b, nyq));
    }
    return 0;
}

int scd_config_check_all(const struct scd_config *cfg, const struct scd_config_msg *m)
{
    int r;
    for (size_t i = 0; i < scd_config_nkeys; i++) {
        r = scd_config_check_value(&scd_config_keys[i], cfg, m, m->key_lines ? m->key_lines[i] : 0);
        if (r < 0)
            return r;
    }
    size_t n = cfg->calibration.n;
    if (n > SCD_CONFIG_CAL_MAX)
        return scd_config_fail(m, 0, "calibration", "point", "more than %d points",
                               SCD_CONFIG_CAL_MAX);
    for (size_t i = 0; i < n; i++) {
        r = scd_config_check_cal_point(cfg, i, m, m->cal_lines ? m->cal_lines[i] : 0);
        if (r < 0)
            return r;
    }
    if (n == 1)
        return scd_config_fail(m, m->cal_lines ? m->cal_lines[0] : 0, "calibration", "point",
                               "a curve needs at least 2 points");
    if ((r = check_can(cfg, m)) < 0 || (r = check_analysis(cfg, m)) < 0 ||
        (r = check_decision(cfg, m)) < 0 || (r = check_compensation(cfg, m)) < 0 ||
        (r = check_mqtt(cfg, m)) < 0)
        return r;
    return 0;
}
