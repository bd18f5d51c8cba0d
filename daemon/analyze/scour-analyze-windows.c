/* scour-analyze --windows FILE --plot OUT: the monitoring record as the method's paper draws
 * its temperature and scour figures: the window means of f and MSR (with their segment standard
 * deviations) against time, coloured by class, the commissioning baseline and the minimum
 * relative changes of the decision as a band around it, and the alerts marked where raised.
 *
 * Input: window JSON lines (scourd's history.jsonl, scour-analyze --candump --json output) or a
 * `mosquitto_sub -v` capture ("topic {json}"), where alert messages are read too. Lines that are
 * not decided windows (a class of scd_decision's) or alert raises and clears are counted and
 * skipped. No limit on the number of windows (the arrays grow). PLplot: PNG, SVG or PDF by the
 * file name. */
#include <errno.h>
#include <jansson.h>
#include <math.h>
#include <plplot.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "daemon/analyze/scour-analyze.h"
#include "daemon/lib/scd_decision.h"

/* Colours by class (the library's enum; its names label the legend). */
static const int class_rgb[SCD_DECISION_N_CLASSES][3] = {
    [SCD_DECISION_NORMAL] = {30, 150, 60},   [SCD_DECISION_SCOUR] = {210, 30, 30},
    [SCD_DECISION_WARMING] = {240, 140, 0},  [SCD_DECISION_REFILLING] = {150, 60, 170},
    [SCD_DECISION_COOLING] = {40, 100, 220}, [SCD_DECISION_INDETERMINATE] = {150, 120, 40},
    [SCD_DECISION_INVALID] = {0, 0, 0},      [SCD_DECISION_BASELINE] = {120, 120, 120}};

struct win {
    double seq, f, fs, m, ms;
    enum scd_decision_class cls;
};

struct alert {
    double seq;
    enum scd_decision_class cls;
    int cleared;
};

struct msgs {
    struct win *w;
    struct alert *al;
    size_t nw, na, capw, capa, skipped, lines;
    double base_f, base_m;
};

static double jnum(json_t *o, const char *k)
{
    json_t *v = json_object_get(o, k);
    return json_is_number(v) ? json_number_value(v) : NAN;
}

/* Room for one more element in *arr (n used of *cap, size bytes each). 0 or -ENOMEM. */
static int room(void **arr, size_t n, size_t *cap, size_t size)
{
    if (n < *cap)
        return 0;
    size_t c = *cap ? 2 * *cap : 1024;
    void *p = realloc(*arr, c * size);
    if (!p)
        return -ENOMEM;
    *arr = p;
    *cap = c;
    return 0;
}

/* A decided window (its class is one of the decision's) or an alert raise/clear; else skipped. */
static int take(struct msgs *m, json_t *o)
{
    const char *type = json_string_value(json_object_get(o, "type"));
    enum scd_decision_class cls;
    if (!type ||
        scd_decision_class_from_name(json_string_value(json_object_get(o, "class")), &cls) < 0) {
        m->skipped++;
        return 0;
    }
    if (strcmp(type, "window") == 0) {
        if (room((void **)&m->w, m->nw, &m->capw, sizeof(*m->w)) < 0)
            return -ENOMEM;
        m->w[m->nw++] = (struct win){jnum(o, "seq"),      jnum(o, "f_mean"),  jnum(o, "f_std"),
                                     jnum(o, "msr_mean"), jnum(o, "msr_std"), cls};
        json_t *b = json_object_get(o, "baseline");
        if (json_is_true(json_object_get(b, "ready"))) {
            m->base_f = jnum(json_object_get(b, "stats"), "f_mean");
            m->base_m = jnum(json_object_get(b, "stats"), "msr_mean");
        }
        return 0;
    }
    const char *ev = json_string_value(json_object_get(o, "event"));
    if (strcmp(type, "alert") != 0 || !ev) {
        m->skipped++;
        return 0;
    }
    if (strcmp(ev, "updated") == 0)
        return 0;
    if (room((void **)&m->al, m->na, &m->capa, sizeof(*m->al)) < 0)
        return -ENOMEM;
    m->al[m->na++] = (struct alert){jnum(o, "seq"), cls, strcmp(ev, "cleared") == 0};
    return 0;
}

static int read_msgs(FILE *f, struct msgs *m)
{
    char *line = NULL;
    size_t cap = 0;
    int rc = 0;
    while (rc == 0 && getline(&line, &cap, f) > 0) {
        m->lines++;
        char *brace = strchr(line, '{');
        json_t *o = brace ? json_loads(brace, JSON_DISABLE_EOF_CHECK, NULL) : NULL;
        if (o)
            rc = take(m, o);
        else
            m->skipped++;
        json_decref(o);
    }
    free(line);
    return rc;
}

static void panel(const struct msgs *m, int which, const struct scd_config *cfg)
{
    const struct win *w = m->w;
    size_t nw = m->nw;
    double xmin = w[0].seq - 0.5, xmax = w[nw - 1].seq + 0.5;
    double ymin = INFINITY, ymax = -INFINITY;
    for (size_t i = 0; i < nw; i++) {
        double v = which ? w[i].m : w[i].f, s = which ? w[i].ms : w[i].fs;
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
    if (which == 0)
        plvpor(0.10, 0.97, 0.58, 0.93);
    else
        plvpor(0.10, 0.97, 0.17, 0.50);
    plsyax(6, 0); /* plain numbers on the axis, not a x10^-1 factor */
    plwind(xmin, xmax, ymin, ymax);
    double base = which ? m->base_m : m->base_f;
    double rel = which ? cfg->decision.min_rel_change_msr : cfg->decision.min_rel_change_f;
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
    if (which == 0)
        pllab("", "f (Hz)",
              "First natural frequency and Mode Shape Ratio per window (mean +- segment std)");
    else
        pllab("window", "MSR = S1/S2", "");
    for (size_t k = 0; k < m->na; k++) {
        const struct alert *a = &m->al[k];
        plcol0(3 + (int)a->cls);
        pllsty(a->cleared ? 3 : 2);
        pljoin(a->seq, ymin, a->seq, ymax);
        pllsty(1);
        if (which == 0) {
            char t[48];
            snprintf(t, sizeof(t), "%s %s", scd_decision_class_name(a->cls),
                     a->cleared ? "cleared" : "raised");
            /* right of the line, or left of it near the right edge */
            int right = a->seq > xmin + 0.75 * (xmax - xmin);
            plschr(0, 0.7);
            plptex(a->seq + (right ? -0.1 : 0.1),
                   ymax - (0.06 + 0.07 * (double)(k % 5)) * (ymax - ymin), 1, 0, right ? 1.0 : 0,
                   t);
            plschr(0, 1.0);
        }
    }
    for (size_t i = 0; i < nw; i++) {
        double v = which ? w[i].m : w[i].f, s = which ? w[i].ms : w[i].fs;
        if (!isfinite(v))
            continue;
        plcol0(3 + (int)w[i].cls);
        PLFLT x = w[i].seq, y = v, lo = v - (isfinite(s) ? s : 0), hi = v + (isfinite(s) ? s : 0);
        plerry(1, &x, &lo, &hi);
        plpoin(1, &x, &y, 17);
    }
}

/* The legend of the classes that occur. */
static void legend(const struct msgs *m)
{
    plvpor(0.10, 0.97, 0.01, 0.06);
    plwind(0, 1, 0, 1);
    plschr(0, 0.8);
    double lx = 0.0;
    for (int c = 0; c < SCD_DECISION_N_CLASSES; c++) {
        int seen = 0;
        for (size_t i = 0; i < m->nw; i++)
            seen |= (int)m->w[i].cls == c;
        if (!seen)
            continue;
        plcol0(3 + c);
        PLFLT x = lx + 0.01, y = 0.5;
        plpoin(1, &x, &y, 17);
        plptex(lx + 0.025, 0.35, 1, 0, 0, scd_decision_class_name((enum scd_decision_class)c));
        lx += 0.14;
    }
    plcol0(1);
    plptex(1.0, 0.35, 1, 0, 1.0, "dashed: baseline; grey: minimum change");
}

int sa_windows_plot(const char *in, const char *out, const struct scd_config *cfg, FILE *diag)
{
    if (!sa_plot_device(out)) {
        fprintf(diag, "scour-analyze: %s: the plot is a .png, .svg or .pdf file\n", out);
        return -EINVAL;
    }
    FILE *f = strcmp(in, "-") == 0 ? stdin : fopen(in, "r");
    if (!f) {
        int e = errno;
        fprintf(diag, "scour-analyze: %s: %s\n", in, strerror(e));
        return -e;
    }
    struct msgs m = {.base_f = NAN, .base_m = NAN};
    int rc = read_msgs(f, &m);
    if (f != stdin)
        fclose(f);
    if (m.skipped)
        fprintf(diag,
                "scour-analyze: %s: %zu of %zu lines were not decided windows or alert "
                "messages\n",
                in, m.skipped, m.lines);
    if (rc == 0 && m.nw < 2) {
        fprintf(diag, "scour-analyze: %s: %zu window(s): nothing to plot\n", in, m.nw);
        rc = -EINVAL;
    }
    if (rc == 0) {
        sa_plot_open(out, "1200x800");
        plscol0(2, 170, 170, 170);
        for (int i = 0; i < SCD_DECISION_N_CLASSES; i++)
            plscol0(3 + i, class_rgb[i][0], class_rgb[i][1], class_rgb[i][2]);
        plinit();
        pladv(0);
        panel(&m, 0, cfg);
        panel(&m, 1, cfg);
        legend(&m);
        plend();
    }
    free(m.w);
    free(m.al);
    return rc;
}
