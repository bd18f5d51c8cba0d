/* scour-analyze (program-internal): offline analysis of a recorded acceleration file.
 * Input readers (CSV; candump logs go through the daemon's own pipeline instead) fill a record;
 * the output functions print per-segment, per-window and mode lines as a table or JSON lines;
 * the plot function draws the singular value diagram. Kept apart so that each input can reuse
 * the same analysis and output. */
#ifndef SCOUR_ANALYZE_H
#define SCOUR_ANALYZE_H

#include <stddef.h>
#include <stdio.h>

#include "dsp/dsp_fdd.h"
#include "dsp/dsp_segment.h"
#include "dsp/dsp_stats.h"

#define SA_MAX_COLS 64

/* A record of samples: x [n x nch] row-major; a malformed input line becomes a NaN row so
 * that the time base stays right and the analysis drops and counts the blocks it touches. */
struct sa_record {
    double *x;
    size_t n, nch, cap;
    size_t n_lines;     /* lines read, header included */
    size_t n_malformed; /* lines that were not usable data (each reported with its number) */
    size_t n_nonfinite; /* parsed values that were NaN or Inf */
    int has_header;
};

/* Reads CSV from f: optional header line (first line only, recognised by a non-numeric field),
 * comma-separated numbers in the C locale. cols: 1-based column numbers to keep (ncols of them),
 * or NULL for all columns. Malformed lines (wrong field count, a field that is not a number, an
 * empty line) are reported on diag as "NAME:LINE: reason" (the first 20, then a count) and kept
 * as NaN rows. Returns 0, or -EINVAL (no data, a selected column beyond the file's columns; a
 * message went to diag), -ENOMEM, -EIO. */
int sa_csv_read(FILE *f, const char *name, const int *cols, size_t ncols, struct sa_record *rec,
                FILE *diag);
void sa_record_free(struct sa_record *rec);

struct sa_out {
    FILE *f;
    int json;
    double fs; /* Hz, for times */
};

void sa_print_header(const struct sa_out *o, const struct dsp_segment_params *p);
/* t0: start of the segment in seconds from the start of the record */
void sa_print_segment(const struct sa_out *o, size_t idx, double t0,
                      const struct dsp_segment_result *r);
void sa_print_window(const struct sa_out *o, size_t idx, size_t first_seg, size_t nseg,
                     int complete, const struct dsp_stats *f, const struct dsp_stats *msr,
                     const struct dsp_stats *msr_s3, const struct dsp_stats *zeta);
/* one of the --modes peaks; shape [nch] */
void sa_print_mode(const struct sa_out *o, size_t rank, const struct dsp_peak *pk,
                   const double complex *shape, size_t nch);

/* Singular value diagram: sv [nf x nch] (lines 0 .. nf-1, df Hz apart), log scale, up to fmax,
 * (f_max, Hz) the band [band_lo, band_hi] marked and the picked peak (pk, may be NULL) labelled.
 * PLplot, device pngcairo. Returns 0 or -EIO. */
int sa_plot(const char *path, const double *sv, size_t nf, size_t nch, double df, double f_max,
            double band_lo, double band_hi, const struct dsp_peak *pk);

/* --candump FILE: scourd's pipeline (scd_pipeline) on a candump log with the daemon's config;
 * prints window (and alert) lines, JSON lines with json = 1 (the MQTT payloads' builder).
 * 0 or -errno (a message went to diag). scour-analyze-candump.c */
struct scd_config;
int sa_candump_run(const char *path, const struct scd_config *cfg, int json, FILE *out, FILE *diag);

/* --windows FILE --plot PNG: f and MSR per window with classes, baseline band and alerts, from
 * window JSON lines or a mosquitto_sub -v capture. 0 or -errno. scour-analyze-windows.c */
int sa_windows_plot(const char *in, const char *png, const struct scd_config *cfg, FILE *diag);

#endif
