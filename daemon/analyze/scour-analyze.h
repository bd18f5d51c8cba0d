/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* scour-analyze (program-internal): scourd's analysis offline, on recorded files. There is one
 * analysis path: a CSV record and a candump log both go through scd_pipeline (the CSV's rows
 * at the sample level, scd_pipeline_samples; the log's frames as scourd gets them) with a
 * configuration built from scourd's own defaults (scd_config), so the windows printed are the
 * windows scourd would publish. The parts: the configuration with the command-line options
 * (scour-analyze-config.c), the CSV reader (scour-analyze-record.c), the two inputs
 * (scour-analyze-csv.c, scour-analyze-candump.c), the window report they share
 * (scour-analyze-report.c), the per-segment and mode lines (scour-analyze-out.c), the
 * figures (scour-analyze-plot.c, scour-analyze-windows.c: a module loaded when a plot is asked
 * for, scour-analyze-module.c). */
#ifndef SCOUR_ANALYZE_H
#define SCOUR_ANALYZE_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "daemon/lib/scd_config.h"
#include "daemon/lib/scd_pipeline.h"
#include "dsp/dsp_fdd.h"
#include "dsp/dsp_segment.h"

#define SA_MAX_COLS      64
#define SA_MAX_OVERRIDES 16
#define SA_NCH           SCD_CONFIG_NSENSORS /* S1, S2, S3: what the pipeline analyses */

/* ---- numbers (scour-analyze-record.c) ---------------------------------------------------- */

/* The parser of the CSV's data fields only (option values and every other number written by
 * people go through drivers/drv_text.h): a decimal number in the C locale at s, after blanks;
 * s must stay readable for 8 bytes past the number (padded buffers). Returns the end of the
 * number (NULL: none). Plain numbers ([+-]digits[.digits][e[+-]digits], up to 19 significant
 * digits, the power of ten within 1e+-22, mantissa below 2^53) are converted by one exact IEEE
 * multiplication or division, which is correctly rounded (Clinger's fast path: the same double
 * as strtod); anything else (longer numbers, inf, nan: counted as non-finite samples) goes to
 * strtod. Why not drv_text: a record is 400 000 fields per 1000 s window, and drv_text (a
 * locale object and strtod_l per number) made the whole `scour-analyze --csv` process of
 * tests/bench/bench_analyze_csv.sh 60 % slower (0.092 s against 0.056 s, median of 5). */
const char *sa_parse_number(const char *s, double *ret);

/* ---- CSV records (scour-analyze-record.c) ------------------------------------------------ */

/* What a CSV record holds (the samples themselves go to a sink, in batches). Row i is sample
 * index i from the first row; malformed lines without a time column, and the rows a time
 * column says are missing, are NaN rows, so the time base stays right and the analysis counts
 * them as missing samples. */
struct sa_record {
    size_t n, nch;      /* rows delivered (NaN rows included), columns kept */
    double fs_time;     /* Hz, from the time column; NaN without one */
    int time_col;       /* 1-based column of the time, 0 = none */
    int has_header;     /* the first line named the columns */
    size_t n_lines;     /* lines read, header included */
    size_t n_good;      /* rows of numbers */
    size_t n_malformed; /* lines that were not usable data (each reported with its number) */
    size_t n_nonfinite; /* parsed values that were NaN or Inf */
    size_t n_gap;       /* rows the time column skips (NaN rows delivered for them) */
};

/* Where the rows go. start: once, when the columns and the rate are known, before the first
 * rows; rows: x [n x nch] row-major for sample indices index .. index + n - 1, in order and
 * without holes. A nonzero return stops the reading (-ECANCELED). */
struct sa_csv_sink {
    int (*start)(void *ctx, const struct sa_record *rec);
    int (*rows)(void *ctx, uint64_t index, const double *x, size_t n);
    void *ctx;
};

/* Reads CSV from f: an optional header line (the first line, recognised by a field that is
 * not a number) naming the columns, then comma-separated numbers, one row per sample. A header
 * column named t, t_..., or time... is the time column (seconds): the rate is taken from its
 * first rows and every row is placed at its sample index by its time, rows it skips becoming
 * NaN rows; a time that goes back or is off the 1/fs grid is an error. cols: 1-based column
 * numbers to keep (ncols), or NULL for every column but the time. A kept column whose name says
 * it is not an acceleration (the time, an index, another unit: f_hz, depth_m, ...) is an error.
 * Malformed lines are reported on diag as "NAME:LINE: ..." (the first 20, then a count). 0, or
 * -EINVAL (no row of numbers, bad header or time column, a selected column beyond the file's;
 * a message went to diag), -ECANCELED (the sink said stop), -ENOMEM, -EIO. */
int sa_csv_read(FILE *f, const char *name, const int *cols, size_t ncols, struct sa_record *rec,
                const struct sa_csv_sink *sink, FILE *diag);

/* ---- configuration (scour-analyze-config.c) ---------------------------------------------- */

/* A config key set from the command line: label (the option, for messages), value as text. */
struct sa_override {
    const char *label, *section, *key;
    char value[64];
};
struct sa_overrides {
    struct sa_override o[SA_MAX_OVERRIDES];
    size_t n;
};

/* Sets (or replaces) key. 0, -ENOSPC, -EINVAL (value too long). */
int sa_override_set(struct sa_overrides *ov, const char *label, const char *section,
                    const char *key, const char *value);
const struct sa_override *sa_override_get(const struct sa_overrides *ov, const char *key);
/* scourd's defaults (path NULL) or the file at path (message on diag). 0 or -errno. */
int sa_config_base(const char *path, struct scd_config *ret, FILE *diag);
/* base with the overrides, through scourd's config parser and validator; a refused value is
 * reported on diag naming its option. 0 or -EINVAL, -ENOMEM. */
int sa_config_apply(const struct scd_config *base, const struct sa_overrides *ov,
                    struct scd_config *ret, FILE *diag);

/* ---- window reports (scour-analyze-report.c, scour-analyze-out.c) ------------------------ */

struct sa_report {
    FILE *out;
    int json;
    int segments;            /* also one line per segment (the CSV analysis) */
    const double *ref_shape; /* [SA_NCH] shape for each segment's MAC, or NULL */
    double fs;               /* Hz */
    uint64_t seg_len;        /* samples */
    unsigned windows, alerts, segs, invalid_segs;
};

/* The table's header line(s); nothing in JSON. */
void sa_report_begin(struct sa_report *r);
/* scd_pipeline_window_fn: a window (JSON: scd_report_window, the MQTT payload's builder) and
 * its alerts; with r->segments its segments first. ctx is a struct sa_report. */
void sa_report_window(void *ctx, const struct scd_pipeline_window *w);

/* The analysis parameters: a "#" line, or a "config" JSON object. */
void sa_print_params(const struct sa_report *r, const struct dsp_segment_params *p,
                     const char *rate_from);
/* One segment's detail; idx counts segments from the start of the record. */
void sa_print_segment(const struct sa_report *r, uint64_t idx, const struct scd_pipeline_seg *s,
                      double mac);
/* The segment table's column header. */
void sa_print_segment_header(const struct sa_report *r);
/* one of the --modes peaks; shape [nch] */
void sa_print_mode(const struct sa_report *r, size_t rank, const struct dsp_peak *pk,
                   const double complex *shape, size_t nch);

/* ---- text placement (scour-analyze-layout.c) --------------------------------------------- */

/* A text's box on the page: page fractions, origin bottom left. */
struct sa_box {
    double x0, y0, x1, y1;
};
/* The cairo drivers' em is about 1.31 times PLplot's character height (plgchr): measured on
 * rendered PNGs (ink width over the summed advance widths, 1.29-1.32 for lower case, capitals,
 * digits); 1.33 keeps the estimate on the safe side. A line of text (ascenders to descenders)
 * is SA_LINE_PER_EM em; a superscript (#u) reaches 0.4 em above it. */
#define SA_EM_PER_HT   1.33
#define SA_LINE_PER_EM 1.1

/* Starts a figure's record of text boxes (written to $SCOUR_ANALYZE_TEXT_BOXES when set). */
void sa_layout_begin(void);
void sa_layout_end(void);
/* Width and height of a text at the current character size, page fractions (estimated from
 * the font's advance widths; PLplot's #u / #d escapes count at the smaller size). */
double sa_text_w(const char *text);
double sa_text_h(void);
/* The box text would have, centred vertically on y, x at fraction just of its width. */
struct sa_box sa_text_box(double x, double y, double just, const char *text);
/* Draws text there (page fractions) in the current colour and size, records it under kind
 * (a word: title, axis, legend, event, ...) and returns its box. The viewport and window are
 * restored. sa_text_vert: the same, reading upwards, centred on (x, y). */
struct sa_box sa_text(double x, double y, double just, const char *text, const char *kind);
struct sa_box sa_text_vert(double x, double y, const char *text, const char *kind);
/* Records the current viewport as a frame (a plot area) named name. */
void sa_frame(const char *name);
/* World coordinates of the current viewport and window to page fractions. */
void sa_world_to_page(double wx, double wy, double *ret_x, double *ret_y);
int sa_box_overlap(struct sa_box a, struct sa_box b);

/* ---- figures (scour-analyze-plot.c, scour-analyze-windows.c) ----------------------------- */

/* The PLplot device for a file name: .png pngcairo, .svg svgcairo, .pdf pdfcairo (any case);
 * NULL for anything else. In the program (scour-analyze-module.c: the options are checked
 * without the module), exported to the module. */
const char *sa_plot_device(const char *path);
/* Starts a PLplot figure into path (device by the name, size "WxH"), white background, colour
 * 1 black; plinit() is the caller's, after its own colours. 0 or -EINVAL (format). */
int sa_plot_open(const char *path, const char *geometry);

/* Singular value diagram: sv [nf x nch] (lines 0 .. nf-1, df Hz apart), log scale, up to
 * f_max (Hz), the band [band_lo, band_hi] marked and the picked peak (pk, may be NULL)
 * labelled; format from the file name. 0, -EINVAL (format, no data), -EIO. */
int sa_plot(const char *path, const double *sv, size_t nf, size_t nch, double df, double f_max,
            double band_lo, double band_hi, const struct dsp_peak *pk);

/* --windows FILE --plot OUT: f and MSR per window with classes, baseline band and alerts (with
 * compensation also the compensated values and the node temperatures), from
 * window JSON lines or a mosquitto_sub -v capture. 0 or -errno (a message went to diag). */
int sa_windows_plot(const char *in, const char *out, const struct scd_config *cfg, FILE *diag);
/* --windows FILE --export OUT: the windows as CSV, one row each (scour-analyze-export.c); FILE
 * or OUT "-" = stdin or stdout. 0 or -errno (after a message on diag). */
int sa_windows_export(const char *in, const char *out, FILE *diag);

/* ---- the plotting module (scour-analyze-module.c) ---------------------------------------- */

/* The figures and the text layout (scour-analyze-plot.c, -windows.c, -layout.c) are a shared
 * object linked against PLplot, loaded only when a plot is asked for: PLplot's tree of shared
 * libraries is then not loaded by the runs that do not plot. The program finds it at
 * SA_PLOT_MODULE (a path below the prefix, from the Makefile) from its own directory's parent:
 * PREFIX/bin/scour-analyze loads PREFIX/SA_PLOT_MODULE, BUILD/bin/scour-analyze
 * BUILD/SA_PLOT_MODULE. The module's one exported symbol is "sa_plot_module"; sa_plot and
 * sa_windows_plot above are in the module only. */
struct sa_plot_module {
    size_t size;         /* sizeof(struct sa_plot_module) of the build that made it */
    const char *version; /* SCOURWATCH_VERSION of that build */
    int (*plot)(const char *path, const double *sv, size_t nf, size_t nch, double df, double f_max,
                double band_lo, double band_hi, const struct dsp_peak *pk);
    int (*windows_plot)(const char *in, const char *out, const struct scd_config *cfg, FILE *diag);
};

/* Loads the module (once; later calls return the same). 0, or -errno of the file (-ENOENT:
 * not there), -ELIBBAD (it did not load, or is from another build); the message, naming the
 * path, went to diag. */
int sa_plot_module_load(const struct sa_plot_module **ret, FILE *diag);

/* ---- the two inputs ---------------------------------------------------------------------- */

/* --candump FILE: the log's frames through scd_pipeline with cfg. 0 or -errno (a message went
 * to diag; a file of which no line is a candump frame is -EBADMSG). */
int sa_candump_run(const char *path, const struct scd_config *cfg, int json, FILE *out, FILE *diag);

struct sa_csv_opts {
    const char *path, *config, *plot;
    const int *cols;
    size_t ncols;
    const double *ref;
    size_t nref;
    long modes;
    double plot_fmax; /* NaN = default */
    double fs;        /* --fs, NaN = not given */
    int json;
    struct sa_overrides ov; /* the options' keys */
};

/* --csv FILE: the record through scd_pipeline; --modes and --plot on the whole record. Returns
 * the exit status: 0, 1 (input or runtime error), EX_USAGE (an option refused by the config). */
int sa_csv_run(const struct sa_csv_opts *o, FILE *out, FILE *diag);

#endif
