/* scour-analyze: the singular value diagram (PLplot; PNG, SVG or PDF by the file name): every
 * singular value spectrum on a log scale against frequency, the search band's edges dashed, the
 * picked peak marked and labelled, as the SVD diagram of the method's paper. PLplot gives axes, log
 * ticks and text without hand-written drawing code. */
#include <errno.h>
#include <math.h>
#include <plplot.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>

#include "daemon/analyze/scour-analyze.h"

const char *sa_plot_device(const char *path)
{
    static const char *const map[][2] = {
        {".png", "pngcairo"}, {".svg", "svgcairo"}, {".pdf", "pdfcairo"}};
    size_t n = strlen(path);
    for (size_t i = 0; i < sizeof(map) / sizeof(map[0]); i++)
        if (n > 4 && strcasecmp(path + n - 4, map[i][0]) == 0)
            return map[i][1];
    return NULL;
}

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
    plcol0(1);
    plenv(0.0, (double)kmax * df, ymin, ymax, 0, 20); /* 20: log y axis */
    pllab("frequency (Hz)", "singular value of G (units#u2#d/Hz)", "FDD singular value spectra");
    static const int colour[][3] = {{0, 0, 0},     {200, 30, 30},  {30, 90, 200},
                                    {30, 150, 60}, {150, 60, 170}, {200, 120, 0}};
    char label[96];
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
        plptex(0.98 * (double)kmax * df, ymax - 0.06 * (ymax - ymin) * (double)(c + 1), 1.0, 0.0,
               1.0, label);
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
    if (pk && pk->s1 > 0.0) {
        PLFLT px = pk->f_hz, py = log10(pk->s1);
        plcol0(2);
        plpoin(1, &px, &py, 9);
        snprintf(label, sizeof(label), "  peak %.4f Hz", pk->f_hz);
        plptex(px, py, 1.0, 0.0, 0.0, label);
    }
    plend();
    free(x);
    free(y);
    struct stat st;
    return stat(path, &st) == 0 && st.st_size > 0 ? 0 : -EIO;
}
