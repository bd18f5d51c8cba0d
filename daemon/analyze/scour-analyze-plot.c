/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* scour-analyze: the singular value diagram (PLplot; PNG, SVG or PDF by the file name): every
 * singular value spectrum on a log scale ((m/s^2)^2/Hz) against frequency, the search band's
 * edges dashed and labelled, the picked peak marked and labelled, as the SVD diagram of the
 * method's paper. PLplot gives axes, log ticks and text without hand-written drawing code; the
 * texts go through sa_text (scour-analyze-layout.c) so that their boxes are known. */
#include <errno.h>
#include <math.h>
#include <plplot.h>
#include <stdio.h>
#include <stdlib.h>
#include <sys/stat.h>

#include "daemon/analyze/scour-analyze.h"
#include "drivers/drv_version.h"

int sa_plot_open(const char *path, const char *geometry)
{
    const char *dev = sa_plot_device(path);
    if (!dev)
        return -EINVAL;
    remove(path);
    plsdev(dev);
    plsfnam(path);
    plsetopt("geometry", geometry);
    plscolbg(255, 255, 255);
    plscol0(1, 0, 0, 0);
    return 0;
}

int sa_plot(const char *path, const double *sv, size_t nf, size_t nch, double df, double f_max,
            double band_lo, double band_hi, const struct dsp_peak *pk)
{
    size_t kmax = (size_t)floor(f_max / df);
    if (kmax >= nf)
        kmax = nf - 1;
    if (kmax < 2 || nch < 1 || !sa_plot_device(path))
        return -EINVAL;
    size_t n = kmax; /* lines 1 .. kmax (DC left out: mean removed, log of 0) */
    PLFLT *x = malloc(n * sizeof(PLFLT)), *y = malloc(n * sizeof(PLFLT));
    if (!x || !y) {
        free(x);
        free(y);
        return -ENOMEM;
    }
    double ymin = INFINITY, ymax = -INFINITY;
    for (size_t k = 1; k <= kmax; k++)
        for (size_t c = 0; c < nch; c++) {
            double v = sv[k * nch + c];
            if (v > 0.0 && isfinite(v)) {
                ymin = fmin(ymin, log10(v));
                ymax = fmax(ymax, log10(v));
            }
        }
    if (!isfinite(ymin)) {
        free(x);
        free(y);
        return -EINVAL;
    }
    ymin = fmax(ymin, ymax - 12.0); /* 12 decades are plenty */
    ymin = floor(ymin), ymax = ceil(ymax + 0.2);

    sa_plot_open(path, "1100x650");
    plinit();
    pladv(0);
    sa_layout_begin();
    plcol0(1);
    plvpor(0.11, 0.97, 0.13, 0.86);
    plwind(0.0, (double)kmax * df, ymin, ymax);
    sa_frame("sv");
    plbox("bcnst", 0, 0, "bcnstvl", 0, 0); /* l: log y axis */
    sa_text(0.54, 0.045, 0.5, "frequency (Hz)", "axis");
    sa_text_vert(0.024, 0.495, "singular values of G ((m/s#u2#d)#u2#d/Hz)", "axis");
    sa_text(0.11, 0.955, 0.0, "FDD singular value spectra", "title");
    static const int colour[][3] = {{0, 0, 0},     {200, 30, 30},  {30, 90, 200},
                                    {30, 150, 60}, {150, 60, 170}, {200, 120, 0}};
    char label[96];
    double lx = 0.97; /* the legend: s1 .. sN with line samples, right-aligned in the title row */
    plschr(0, 0.85);
    for (size_t c = nch; c-- > 0;) {
        snprintf(label, sizeof(label), "s%zu", c + 1);
        lx -= sa_text_w(label) + 0.045;
    }
    for (size_t c = 0; c < nch; c++) {
        const int *rgb = colour[c % 6];
        plscol0(2 + (int)(c % 6), rgb[0], rgb[1], rgb[2]);
        plcol0(2 + (int)(c % 6));
        plwidth(c == 0 ? 2.0 : 1.0);
        size_t m = 0;
        for (size_t k = 1; k <= kmax; k++) {
            double v = sv[k * nch + c];
            x[m] = (double)k * df;
            y[m] = v > 0.0 && isfinite(v) ? fmax(log10(v), ymin) : ymin;
            m++;
        }
        plline((PLINT)m, x, y);
        snprintf(label, sizeof(label), "s%zu", c + 1);
        PLFLT sx[2] = {lx, lx + 0.03}, sy[2] = {0.955, 0.955};
        plvpor(0, 1, 0, 1);
        plwind(0, 1, 0, 1);
        plline(2, sx, sy);
        sa_text(lx + 0.035, 0.955, 0.0, label, "legend");
        lx += 0.045 + sa_text_w(label);
        plvpor(0.11, 0.97, 0.13, 0.86);
        plwind(0.0, (double)kmax * df, ymin, ymax);
    }
    plwidth(1.0);
    plcol0(1);
    pllsty(2);
    PLFLT bx[2], by[2] = {ymin, ymax};
    bx[0] = bx[1] = band_lo;
    plline(2, bx, by);
    bx[0] = bx[1] = band_hi;
    plline(2, bx, by);
    pllsty(1);
    /* the band's edges, labelled above the frame: low left of its line, high right of its
     * line, each turned to the other side where it would leave the frame, and the high one a
     * row up where the two would overlap */
    plschr(0, 0.75);
    double px, py, plo, phi;
    sa_world_to_page(band_lo, ymax, &plo, &py);
    sa_world_to_page(band_hi, ymax, &phi, &py);
    char hi[48];
    snprintf(label, sizeof(label), "band from %.2f Hz", band_lo);
    snprintf(hi, sizeof(hi), "to %.2f Hz", band_hi);
    double jl = sa_text_box(plo - 0.003, 0.88, 1.0, label).x0 < 0.11 ? 0.0 : 1.0;
    struct sa_box bl = sa_text(plo + (jl > 0.5 ? -0.003 : 0.003), 0.88, jl, label, "band");
    double jh = sa_text_box(phi + 0.003, 0.88, 0.0, hi).x1 > 0.995 ? 1.0 : 0.0;
    double xh = phi + (jh > 0.5 ? -0.003 : 0.003), yh = 0.88;
    if (sa_box_overlap(sa_text_box(xh, yh, jh, hi), bl))
        yh = 0.905;
    sa_text(xh, yh, jh, hi, "band");
    if (pk && pk->s1 > 0.0) {
        PLFLT mx = pk->f_hz, my = log10(pk->s1);
        plcol0(2);
        plpoin(1, &mx, &my, 9);
        sa_world_to_page(mx, my, &px, &py);
        snprintf(label, sizeof(label), "peak %.4f Hz", pk->f_hz);
        sa_text(px + 0.01, fmin(py, 0.85), 0.0, label, "peak");
    }
    plschr(0, 1.0);
    sa_layout_end();
    plend();
    free(x);
    free(y);
    struct stat st;
    return stat(path, &st) == 0 && st.st_size > 0 ? 0 : -EIO;
}

/* What scour-analyze-module.c looks up (the module is built with hidden visibility: this is
 * its one exported symbol). */
__attribute__((visibility("default")))
const struct sa_plot_module sa_plot_module = {.size = sizeof(struct sa_plot_module),
                                              .version = SCOURWATCH_VERSION,
                                              .plot = sa_plot,
                                              .windows_plot = sa_windows_plot};
