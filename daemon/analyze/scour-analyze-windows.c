/* scour-analyze --windows FILE --plot OUT.png: the monitoring record as the method's paper draws
 * its temperature and scour figures: the window means of f and MSR (with their segment standard
 * deviations) against time, coloured by class, the commissioning baseline and the minimum
 * relative changes of the decision as a band around it, and the alerts marked where raised.
 *
 * Input: window JSON lines (scourd's history.jsonl, scour-analyze --candump --json output) or a
 * `mosquitto_sub -v` capture ("topic {json}"), where alert messages are read too. Lines that are
 * not window or alert objects are counted and skipped. PLplot (pngcairo). */
#include <errno.h>
#include <jansson.h>
#include <math.h>
#include <plplot.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "daemon/lib/scd_config.h"
#include "daemon/analyze/scour-analyze.h"

#define MAXW 100000
#define MAXA 1000

struct win {
    double seq, f, fs, m, ms;
    int cls; /* index into classes[] */
};

static const char *const classes[] = {"baseline", "normal",     "scour",
                                      "warming",  "cooling",    "refilling",
                                      "invalid",  "incomplete", "indeterminate"};
static const int class_rgb[][3] = {{120, 120, 120}, {30, 150, 60},  {210, 30, 30},
                                   {240, 140, 0},   {40, 100, 220}, {150, 60, 170},
                                   {0, 0, 0},       {0, 0, 0},      {150, 120, 40}};
#define NCLS (sizeof(classes) / sizeof(classes[0]))

static int class_index(const char *c)
{
    for (size_t i = 0; c && i < NCLS; i++)
        if (strcmp(c, classes[i]) == 0)
            return (int)i;
    return 6;
}

static double jnum(json_t *o, const char *k)
{
    json_t *v = json_object_get(o, k);
    return json_is_number(v) ? json_number_value(v) : NAN;
}

struct alert {
    double seq;
    int cls;
    int cleared;
};

int sa_windows_plot(const char *in, const char *png, const struct scd_config *cfg, FILE *diag)
{
    FILE *f = strcmp(in, "-") == 0 ? stdin : fopen(in, "r");
    if (!f) {
        fprintf(diag, "scour-analyze: %s: %s\n", in, strerror(errno));
        return -errno;
    }
    struct win *w = malloc(MAXW * sizeof(*w));
    struct alert *al = malloc(MAXA * sizeof(*al));
    if (!w || !al) {
        free(w);
        free(al);
        if (f != stdin)
            fclose(f);
        return -ENOMEM;
    }
    size_t nw = 0, na = 0, skipped = 0, lineno = 0;
    double base_f = NAN, base_m = NAN;
    char *line = NULL;
    size_t cap = 0;
    while (getline(&line, &cap, f) > 0) {
        lineno++;
        char *brace = strchr(line, '{');
        json_t *o = brace ? json_loads(brace, JSON_DISABLE_EOF_CHECK, NULL) : NULL;
        const char *type = o ? json_string_value(json_object_get(o, "type")) : NULL;
        if (type && strcmp(type, "window") == 0 && nw < MAXW) {
            struct win *x = &w[nw++];
            x->seq = jnum(o, "seq");
            x->f = jnum(o, "f_mean");
            x->fs = jnum(o, "f_std");
            x->m = jnum(o, "msr_mean");
            x->ms = jnum(o, "msr_std");
            x->cls = class_index(json_string_value(json_object_get(o, "class")));
            json_t *bs = json_object_get(json_object_get(o, "baseline"), "stats");
            if (json_is_true(json_object_get(json_object_get(o, "baseline"), "ready"))) {
                base_f = jnum(bs, "f_mean");
                base_m = jnum(bs, "msr_mean");
            }
        } else if (type && strcmp(type, "alert") == 0 && na < MAXA) {
            const char *ev = json_string_value(json_object_get(o, "event"));
            if (ev && strcmp(ev, "updated") != 0) {
                al[na].seq = jnum(o, "seq");
                al[na].cls = class_index(json_string_value(json_object_get(o, "class")));
                al[na].cleared = strcmp(ev, "cleared") == 0;
                na++;
            }
        } else {
            skipped++;
        }
        json_decref(o);
    }
    free(line);
    if (f != stdin)
        fclose(f);
    if (skipped)
        fprintf(diag, "scour-analyze: %s: %zu of %zu lines were not window or alert messages\n", in,
                skipped, lineno);
    int rc = 0;
    if (nw < 2) {
        fprintf(diag, "scour-analyze: %s: %zu window(s): nothing to plot\n", in, nw);
        rc = -EINVAL;
        goto out;
    }

    remove(png);
    plsdev("pngcairo");
    plsfnam(png);
    plsetopt("geometry", "1200x800");
    plscolbg(255, 255, 255);
    plscol0(1, 0, 0, 0);
    plscol0(2, 170, 170, 170);
    for (size_t i = 0; i < NCLS; i++)
        plscol0(3 + (int)i, class_rgb[i][0], class_rgb[i][1], class_rgb[i][2]);
    plinit();
    pladv(0);
    double xmin = w[0].seq - 0.5, xmax = w[nw - 1].seq + 0.5;
    for (int panel = 0; panel < 2; panel++) {
        double ymin = INFINITY, ymax = -INFINITY;
        for (size_t i = 0; i < nw; i++) {
            double v = panel ? w[i].m : w[i].f, s = panel ? w[i].ms : w[i].fs;
            if (!isfinite(v))
                continue;
            s = isfinite(s) ? s : 0;
            ymin = fmin(ymin, v - s);
            ymax = fmax(ymax, v + s);
        }
        if (!isfinite(ymin)) {
            ymin = 0;
            ymax = 1;
        }
        double pad = 0.08 * (ymax - ymin + 1e-12);
        ymin -= pad;
        ymax += pad;
        plcol0(1);
        if (panel == 0)
            plvpor(0.10, 0.97, 0.58, 0.93);
        else
            plvpor(0.10, 0.97, 0.17, 0.50);
        plsyax(6, 0); /* plain numbers on the axis, not a x10^-1 factor */
        plwind(xmin, xmax, ymin, ymax);
        double base = panel ? base_m : base_f;
        double rel = panel ? cfg->decision.min_rel_change_msr : cfg->decision.min_rel_change_f;
        if (isfinite(base)) {
            /* the band of changes too small to count, around the baseline */
            PLFLT bx[4] = {xmin, xmax, xmax, xmin};
            PLFLT by[4] = {base * (1 - rel), base * (1 - rel), base * (1 + rel), base * (1 + rel)};
            plscol0a(2, 170, 170, 170, 0.35);
            plcol0(2);
            plfill(4, bx, by);
            plcol0(1);
            pllsty(2);
            pljoin(xmin, base, xmax, base);
            pllsty(1);
        }
        plbox("bcnst", 0, 0, "bcnstv", 0, 0);
        if (panel == 0)
            pllab("", "f (Hz)",
                  "First natural frequency and Mode Shape Ratio per window (mean +- segment std)");
        else
            pllab("window", "MSR = S1/S2", "");
        for (size_t k = 0; k < na; k++) {
            plcol0(3 + al[k].cls);
            pllsty(al[k].cleared ? 3 : 2);
            pljoin(al[k].seq, ymin, al[k].seq, ymax);
            pllsty(1);
            if (panel == 0) {
                char t[48];
                snprintf(t, sizeof(t), "%s %s", classes[al[k].cls],
                         al[k].cleared ? "cleared" : "raised");
                /* right of the line, or left of it near the right edge */
                int right = al[k].seq > xmin + 0.75 * (xmax - xmin);
                plschr(0, 0.7);
                plptex(al[k].seq + (right ? -0.1 : 0.1),
                       ymax - (0.06 + 0.07 * (double)(k % 5)) * (ymax - ymin), 1, 0,
                       right ? 1.0 : 0, t);
                plschr(0, 1.0);
            }
        }
        for (size_t i = 0; i < nw; i++) {
            double v = panel ? w[i].m : w[i].f, s = panel ? w[i].ms : w[i].fs;
            if (!isfinite(v))
                continue;
            plcol0(3 + w[i].cls);
            PLFLT x = w[i].seq, y = v, lo = v - (isfinite(s) ? s : 0),
                  hi = v + (isfinite(s) ? s : 0);
            plerry(1, &x, &lo, &hi);
            plpoin(1, &x, &y, 17);
        }
    }
    /* legend of the classes that occur */
    plvpor(0.10, 0.97, 0.01, 0.06);
    plwind(0, 1, 0, 1);
    plschr(0, 0.8);
    double lx = 0.0;
    for (size_t c = 0; c < NCLS; c++) {
        int seen = 0;
        for (size_t i = 0; i < nw; i++)
            seen |= w[i].cls == (int)c;
        if (!seen)
            continue;
        plcol0(3 + (int)c);
        PLFLT x = lx + 0.01, y = 0.5;
        plpoin(1, &x, &y, 17);
        plptex(lx + 0.025, 0.35, 1, 0, 0, classes[c]);
        lx += 0.14;
    }
    plcol0(1);
    plptex(1.0, 0.35, 1, 0, 1.0, "dashed: baseline; grey: minimum change");
    plend();
out:
    free(w);
    free(al);
    return rc;
}
