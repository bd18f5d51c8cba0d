/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* FDD on an external record nobody on this project wrote: the simulated 5-storey shear frame of
 * knutankv/koma (../shared/external/koma-shearframe, see its README). All five modes must be
 * found within 1 % of the EFFECTIVE frequencies of its trapezoidal time stepping at dt = 1/12 s,
 * f_eff = (2/dt) atan(omega dt / 2) / (2 pi) (the README's formula, computed here from the
 * reference omega), with MAC >= 0.98 against the reference shapes (issue 4). Skipped with a
 * message when the folder is absent. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <complex.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dsp/dsp_fdd.h"
#include "dsp/dsp_segment.h"

#define NCH   5
#define NMODE 5
#define FS    12.0

static FILE *open_external(const char *name, char *path, size_t len)
{
    const char *top = getenv("SCOURWATCH_TOP");
    snprintf(path, len, "%s/../shared/external/koma-shearframe/%s", top ? top : ".", name);
    return fopen(path, "r");
}

/* Reads numeric rows of `ncol` comma-separated values, skipping a header line. */
static size_t read_rows(FILE *f, double *out, size_t maxrows, int ncol)
{
    char line[1024];
    size_t n = 0;
    while (n < maxrows && fgets(line, sizeof(line), f)) {
        char *p = line, *end;
        int c;
        for (c = 0; c < ncol; c++) {
            double v = strtod(p, &end);
            if (end == p)
                break;
            out[n * ncol + c] = v;
            p = end;
            if (*p == ',')
                p++;
        }
        if (c == ncol)
            n++;
    }
    return n;
}

static void test_koma_shearframe(void **state)
{
    (void)state;
    char path[4096];
    FILE *fd = open_external("data_shearframe.csv", path, sizeof(path));
    if (!fd) {
        print_message("SKIP: external record %s absent (../shared/external/koma-shearframe)\n",
                      path);
        skip();
    }
    FILE *fr = open_external("reference_modes.csv", path, sizeof(path));
    assert_non_null(fr);
    const size_t nmax = 14400;
    double *x = malloc(sizeof(double) * nmax * NCH);
    size_t n = read_rows(fd, x, nmax, NCH);
    fclose(fd);
    assert_int_equal(n, 14400); /* README: 14400 rows x 5 channels */
    double ref[NMODE][4 + NCH] = {{0}};
    assert_int_equal(read_rows(fr, &ref[0][0], NMODE, 4 + NCH), NMODE);
    fclose(fr);

    struct dsp_segment_params p;
    dsp_segment_params_default(&p);
    p.fs = FS;
    p.nch = NCH;
    p.n = n;
    p.nperseg = 2048; /* as the README's scipy check: 170 s blocks, 12 averages */
    p.noverlap = 1024;
    p.nfft = 8192;
    p.band_lo = 0.1;
    p.band_hi = 0.3;
    p.ch_s1 = 0;
    p.ch_s2 = 1;
    p.ch_s3 = 2;
    p.efdd = 0;
    struct dsp_segment *s = NULL;
    assert_int_equal(dsp_segment_new(&p, &s), 0);
    struct dsp_segment_result r;
    assert_int_equal(dsp_segment_execute(s, x, NULL, &r), 0);
    assert_true(r.valid);
    size_t nf = dsp_segment_nf(s);
    double df = dsp_segment_df(s);
    int err;
    struct dsp_fdd *fdd = dsp_segment_decompose(s, 1, nf, &err);
    assert_non_null(fdd);
    struct dsp_peak pk[NMODE];
    /* 0.1-1.5 Hz holds all five modes; min_sep 40 lines = 0.06 Hz (the closest modes are
     * 0.14 Hz apart) */
    int np = dsp_fdd_peaks(fdd, (size_t)(0.1 / df), (size_t)(1.5 / df), df, 40, NMODE, pk);
    assert_int_equal(np, NMODE);
    const double dt = 1.0 / FS;
    for (int m = 0; m < NMODE; m++) {
        double f_eff = (2.0 / dt) * atan(ref[m][1] * dt / 2.0) / (2.0 * M_PI);
        int best = 0;
        for (int i = 0; i < np; i++)
            if (fabs(pk[i].f_hz - f_eff) < fabs(pk[best].f_hz - f_eff))
                best = i;
        double mac = dsp_mac_real(dsp_fdd_u1(fdd) + pk[best].line * NCH, &ref[m][4], NCH);
        print_message("koma mode %d: f %.4f Hz (effective %.4f, nominal %.4f) err %+.2f %% "
                      "MAC %.4f\n",
                      m + 1, pk[best].f_hz, f_eff, ref[m][2], 100.0 * (pk[best].f_hz / f_eff - 1),
                      mac);
        assert_true(fabs(pk[best].f_hz / f_eff - 1.0) < 0.01); /* 1 %: issue 4 */
        assert_true(mac >= 0.98);                              /* issue 4 */
    }
    dsp_segment_free(s);
    free(x);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_koma_shearframe),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
