/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* scour-analyze --windows FILE --plot OUT: the monitoring record as the method's paper draws
 * its temperature and scour figures: the window means of f and MSR (with their segment standard
 * deviations) against time, coloured by class, the commissioning baseline and the minimum
 * relative changes of the decision as a band around it, and the alerts marked where raised.
 * With temperature compensation (windows with a "compensation" object) also the compensated
 * values (baseline mean x (1 + f_comp_rel), (1 + msr_comp_rel)), the windows in training and
 * outside the training range shaded, and a third panel of the nodes' temperatures (temp_c).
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
#include <time.h>

#include "daemon/analyze/scour-analyze.h"
#include "daemon/lib/scd_decision.h"

/* Colours by class (the library's enum; its names label the legend); the last entry is the
 * incomplete last window of a record (class "incomplete" in scd_report's JSON: no verdict). */
#define INCOMPLETE SCD_DECISION_N_CLASSES
static const int class_rgb[SCD_DECISION_N_CLASSES + 1][3] = {
    [SCD_DECISION_NORMAL] = {30, 150, 60},
    [SCD_DECISION_SCOUR] = {210, 30, 30},
    [SCD_DECISION_WARMING] = {240, 140, 0},
    [SCD_DECISION_REFILLING] = {150, 60, 170},
    [SCD_DECISION_COOLING] = {40, 100, 220},
    [SCD_DECISION_INDETERMINATE] = {150, 120, 40},
    [SCD_DECISION_INVALID] = {0, 0, 0},
    [SCD_DECISION_BASELINE] = {120, 120, 120},
    [INCOMPLETE] = {60, 60, 60}};

/* The compensation's state of a window (scd_envcomp's status names); NONE: no compensation
 * object (compensation off, or a record from before it). */
enum comp { COMP_NONE, COMP_TRAINING, COMP_ON, COMP_OUTSIDE, COMP_NO_INPUT };

struct win {
    double seq, f, fs, m, ms;
    double t;      /* end of the window: s since 1970 (UTC), NaN without end_utc */
    int cls;       /* enum scd_decision_class, or INCOMPLETE */
    int comp;      /* enum comp */
    double fc, mc; /* compensated f (Hz) and MSR: the window's baseline mean x (1 + f_comp_rel),
                      (1 + msr_comp_rel); NaN unless compensated */
    double temp[SA_NCH]; /* degC, the nodes' temperatures (temp_c; NaN: none) */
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
    int comp; /* some window carries a compensation object: the compensated figure */
};

static double jnum(json_t *o, const char *k)
{
    json_t *v = json_object_get(o, k);
    return json_is_number(v) ? json_number_value(v) : NAN;
}

/* An ISO 8601 UTC time as scd_report writes it ("2026-01-01T00:16:40.010Z"): s since 1970;
 * NaN for NULL or anything else. */
static double utc(const char *s)
{
    struct tm tm = {0};
    int ms = 0, n = 0;
    if (!s ||
        sscanf(s, "%4d-%2d-%2dT%2d:%2d:%2d.%3dZ%n", &tm.tm_year, &tm.tm_mon, &tm.tm_mday,
               &tm.tm_hour, &tm.tm_min, &tm.tm_sec, &ms, &n) != 7 ||
        s[n] != '\0')
        return NAN;
    tm.tm_year -= 1900;
    tm.tm_mon -= 1;
    return (double)timegm(&tm) + ms / 1000.0;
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

/* The compensation object of window o into w (fc, mc from the window's own baseline). */
static void take_comp(struct win *w, json_t *o)
{
    static const char *const names[] = {[COMP_TRAINING] = "training",
                                        [COMP_ON] = "compensated",
                                        [COMP_OUTSIDE] = "outside_training_range",
                                        [COMP_NO_INPUT] = "no_input"};
    json_t *c = json_object_get(o, "compensation");
    const char *st = json_string_value(json_object_get(c, "status"));
    w->comp = COMP_NONE;
    w->fc = w->mc = NAN;
    for (int i = COMP_TRAINING; st && i <= COMP_NO_INPUT; i++)
        if (strcmp(st, names[i]) == 0)
            w->comp = i;
    if (json_is_object(c) && w->comp == COMP_NONE)
        w->comp = COMP_NO_INPUT; /* an object with a status of no meaning here: no values */
    json_t *stats = json_object_get(json_object_get(o, "baseline"), "stats");
    if (w->comp == COMP_ON) {
        w->fc = jnum(stats, "f_mean") * (1.0 + jnum(c, "f_comp_rel"));
        w->mc = jnum(stats, "msr_mean") * (1.0 + jnum(c, "msr_comp_rel"));
    }
    json_t *t = json_object_get(o, "temp_c");
    for (int i = 0; i < SA_NCH; i++) {
        char k[8];
        snprintf(k, sizeof(k), "s%d", i + 1);
        w->temp[i] = jnum(t, k);
    }
}

/* A decided window (its class is one of the decision's) or an alert raise/clear; else skipped. */
static int take(struct msgs *m, json_t *o)
{
    const char *type = json_string_value(json_object_get(o, "type"));
    const char *name = json_string_value(json_object_get(o, "class"));
    enum scd_decision_class cls = SCD_DECISION_INVALID;
    int incomplete = type && name && strcmp(type, "window") == 0 && strcmp(name, "incomplete") == 0;
    if (!type || (!incomplete && scd_decision_class_from_name(name, &cls) < 0)) {
        m->skipped++;
        return 0;
    }
    if (strcmp(type, "window") == 0) {
        if (room((void **)&m->w, m->nw, &m->capw, sizeof(*m->w)) < 0)
            return -ENOMEM;
        m->w[m->nw++] = (struct win){jnum(o, "seq"),
                                     jnum(o, "f_mean"),
                                     jnum(o, "f_std"),
                                     jnum(o, "msr_mean"),
                                     jnum(o, "msr_std"),
                                     utc(json_string_value(json_object_get(o, "end_utc"))),
                                     incomplete ? INCOMPLETE : (int)cls,
                                     COMP_NONE,
                                     NAN,
                                     NAN,
                                     {NAN, NAN, NAN}};
        take_comp(&m->w[m->nw - 1], o);
        m->comp |= m->w[m->nw - 1].comp != COMP_NONE;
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

/* The page: panels share the x range; the event track lies between the title and the f panel,
 * the legend under the time axis (page fractions). */
#define VP_X0    0.10
#define VP_X1    0.97
#define TRACK_Y0 0.795
#define TRACK_Y1 0.925
#define NROWS    3

/* The panels' bottom and top: f, MSR; with compensation f, MSR and the node temperatures,
 * the time axis's label higher to leave four rows of legend under it. */
static const double panel_y[2][3][2] = {{{0.50, TRACK_Y0 - 0.005}, {0.19, 0.475}},
                                        {{0.585, TRACK_Y0 - 0.005}, {0.395, 0.57}, {0.215, 0.38}}};
static const double xlabel_y[2] = {0.11, 0.14};

/* Colours beyond the classes' (3 .. 3 + INCOMPLETE): the compensated values, the shades of the
 * windows in training and outside the training range, the nodes' temperatures. */
#define COL_COMP     (4 + INCOMPLETE)
#define COL_TRAINING (COL_COMP + 1)
#define COL_OUTSIDE  (COL_COMP + 2)
#define COL_NODE     (COL_COMP + 3) /* .. + SA_NCH - 1 */
#define N_COLOURS    (COL_NODE + SA_NCH)
static const int extra_rgb[][4] = {{0, 150, 160, 100}, {120, 170, 240, 25}, {240, 160, 60, 35},
                                   {60, 60, 60, 100},  {30, 90, 200, 100},  {200, 120, 0, 100}};

/* The x axis: the windows' ends in UTC (s since 1970) when every window has end_utc, else
 * hours from the start of the record (seq x the window length). */
struct xaxis {
    int utc;
    double win; /* a window's length in x units */
    double min, max, tick;
    const char *fmt;
    char label[128];
};

static double xof(const struct msgs *m, const struct xaxis *ax, double seq)
{
    size_t lo = 0, hi = m->nw; /* the window of that seq (history order is seq order) */
    while (lo < hi) {
        size_t mid = lo + (hi - lo) / 2;
        if (m->w[mid].seq < seq)
            lo = mid + 1;
        else
            hi = mid;
    }
    if (lo < m->nw && m->w[lo].seq == seq && ax->utc)
        return m->w[lo].t;
    if (!ax->utc)
        return seq * ax->win;
    return m->w[0].t + (seq - m->w[0].seq) * ax->win;
}

static void set_xaxis(const struct msgs *m, const struct scd_config *cfg, struct xaxis *ax)
{
    double win_s = cfg->analysis.segment_s * cfg->analysis.segments_per_window;
    ax->utc = 1;
    for (size_t i = 0; i < m->nw; i++)
        ax->utc &= isfinite(m->w[i].t);
    ax->win = ax->utc ? win_s : win_s / 3600.0;
    double x0 = xof(m, ax, m->w[0].seq), x1 = xof(m, ax, m->w[m->nw - 1].seq);
    ax->min = x0 - 0.5 * ax->win;
    ax->max = x1 + 0.5 * ax->win;
    ax->tick = 0.0;
    ax->fmt = NULL;
    if (!ax->utc) {
        snprintf(ax->label, sizeof(ax->label), "end of window, hours from the start (h)");
        return;
    }
    static const double steps[] = {600,     1200,    1800,     3600,    7200,   10800,
                                   21600,   43200,   86400,    172800,  604800, 1209600,
                                   2419200, 7776000, 15552000, 31536000};
    double span = ax->max - ax->min;
    ax->tick = steps[sizeof(steps) / sizeof(steps[0]) - 1];
    for (size_t i = 0; i < sizeof(steps) / sizeof(steps[0]); i++)
        if (span / steps[i] <= 8.0) {
            ax->tick = steps[i];
            break;
        }
    ax->fmt = ax->tick < 86400 ? "%H:%M" : ax->tick < 31536000 ? "%m-%d" : "%Y";
    char a[32], b[32];
    time_t t0 = (time_t)x0, t1 = (time_t)x1;
    struct tm tm0, tm1;
    gmtime_r(&t0, &tm0);
    gmtime_r(&t1, &tm1);
    strftime(a, sizeof(a), "%Y-%m-%d %H:%M", &tm0);
    strftime(b, sizeof(b), "%Y-%m-%d %H:%M", &tm1);
    snprintf(ax->label, sizeof(ax->label), "end of window (UTC), %s to %s", a, b);
}

/* The windows in compensation training and those outside the training range, shaded over the
 * current panel's height (ymin .. ymax). */
static void shade(const struct msgs *m, const struct xaxis *ax, double ymin, double ymax)
{
    for (size_t i = 0, j; i < m->nw; i = j) {
        int st = m->w[i].comp;
        for (j = i + 1; j < m->nw && m->w[j].comp == st; j++) /* a run: one fill (alpha) */
            ;
        if (st != COMP_TRAINING && st != COMP_OUTSIDE)
            continue;
        double x0 = xof(m, ax, m->w[i].seq) - 0.5 * ax->win,
               x1 = xof(m, ax, m->w[j - 1].seq) + 0.5 * ax->win;
        PLFLT bx[4] = {x0, x1, x1, x0}, by[4] = {ymin, ymin, ymax, ymax};
        plcol0(st == COMP_TRAINING ? COL_TRAINING : COL_OUTSIDE);
        plfill(4, bx, by);
    }
    plcol0(1);
}

/* The compensated values (which: 0 f, 1 MSR) as a line through the compensated windows, broken
 * where a window is not compensated, with an open square at each. */
static void comp_line(const struct msgs *m, const struct xaxis *ax, int which)
{
    plcol0(COL_COMP);
    plwidth(1.5);
    for (size_t i = 1; i < m->nw; i++) {
        double a = which ? m->w[i - 1].mc : m->w[i - 1].fc, b = which ? m->w[i].mc : m->w[i].fc;
        if (isfinite(a) && isfinite(b))
            pljoin(xof(m, ax, m->w[i - 1].seq), a, xof(m, ax, m->w[i].seq), b);
    }
    plwidth(1.0);
    plssym(0, 0.6);
    for (size_t i = 0; i < m->nw; i++) {
        PLFLT x = xof(m, ax, m->w[i].seq), y = which ? m->w[i].mc : m->w[i].fc;
        if (isfinite(y))
            plpoin(1, &x, &y, 13);
    }
    plssym(0, 1.0);
    plcol0(1);
}

/* The nodes' temperatures (degC) against the same time axis, the compensation's shades behind;
 * a node that never reported one is left out (and out of the legend). */
static void temp_panel(const struct msgs *m, const struct xaxis *ax, int *ret_seen)
{
    double ymin = INFINITY, ymax = -INFINITY;
    for (size_t i = 0; i < m->nw; i++)
        for (int k = 0; k < SA_NCH; k++)
            if (isfinite(m->w[i].temp[k])) {
                ymin = fmin(ymin, m->w[i].temp[k]);
                ymax = fmax(ymax, m->w[i].temp[k]);
                ret_seen[k] = 1;
            }
    if (!isfinite(ymin)) {
        ymin = 0;
        ymax = 20;
    }
    double pad = 0.08 * (ymax - ymin) + 0.5;
    ymin -= pad;
    ymax += pad;
    plcol0(1);
    plvpor(VP_X0, VP_X1, panel_y[1][2][0], panel_y[1][2][1]);
    plwind(ax->min, ax->max, ymin, ymax);
    sa_frame("temperature");
    shade(m, ax, ymin, ymax);
    if (ax->fmt)
        pltimefmt(ax->fmt);
    plbox(ax->utc ? "bcdnst" : "bcnst", ax->tick, 0, "bcnstv", 0, 0);
    for (int k = 0; k < SA_NCH; k++) {
        plcol0(COL_NODE + k);
        pllsty(k == 2 ? 2 : 1); /* S3 dashed: on the deck with S1, its line lies near S1's */
        for (size_t i = 1; i < m->nw; i++) {
            double a = m->w[i - 1].temp[k], b = m->w[i].temp[k];
            if (isfinite(a) && isfinite(b))
                pljoin(xof(m, ax, m->w[i - 1].seq), a, xof(m, ax, m->w[i].seq), b);
        }
        pllsty(1);
    }
    plcol0(1);
}

static void panel(const struct msgs *m, int which, const struct scd_config *cfg,
                  const struct xaxis *ax)
{
    const struct win *w = m->w;
    size_t nw = m->nw;
    double xmin = ax->min, xmax = ax->max;
    double ymin = INFINITY, ymax = -INFINITY;
    for (size_t i = 0; i < nw; i++) {
        double v = which ? w[i].m : w[i].f, s = which ? w[i].ms : w[i].fs,
               c = which ? w[i].mc : w[i].fc;
        if (isfinite(c)) {
            ymin = fmin(ymin, c);
            ymax = fmax(ymax, c);
        }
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
    plvpor(VP_X0, VP_X1, panel_y[m->comp][which][0], panel_y[m->comp][which][1]);
    plsyax(6, 0); /* plain numbers on the axis, not a x10^-1 factor */
    plwind(xmin, xmax, ymin, ymax);
    sa_frame(which ? "msr" : "f");
    shade(m, ax, ymin, ymax);
    double base = which ? m->base_m : m->base_f;
    double rel = which ? cfg->decision.min_rel_change_msr : cfg->decision.min_rel_change_f;
    if (isfinite(base)) {
        /* the band of changes too small to count, around the baseline */
        PLFLT bx[4] = {xmin, xmax, xmax, xmin};
        PLFLT by[4] = {base * (1 - rel), base * (1 - rel), base * (1 + rel), base * (1 + rel)};
        plcol0(2);
        plfill(4, bx, by);
        plcol0(1);
        pllsty(2);
        pljoin(xmin, base, xmax, base);
        pllsty(1);
    }
    if (ax->fmt)
        pltimefmt(ax->fmt);
    const char *xopt = which == 1 && !m->comp ? (ax->utc ? "bcdnst" : "bcnst") : "bcst";
    plbox(xopt, ax->tick, 0, "bcnstv", 0, 0);
    for (size_t k = 0; k < m->na; k++) {
        const struct alert *a = &m->al[k];
        double x = xof(m, ax, a->seq);
        plcol0(3 + (int)a->cls);
        pllsty(a->cleared ? 3 : 2);
        pljoin(x, ymin, x, ymax);
        pllsty(1);
    }
    for (size_t i = 0; i < nw; i++) {
        double v = which ? w[i].m : w[i].f, s = which ? w[i].ms : w[i].fs;
        if (!isfinite(v))
            continue;
        plcol0(3 + w[i].cls);
        PLFLT x = xof(m, ax, w[i].seq), y = v, lo = v - (isfinite(s) ? s : 0),
              hi = v + (isfinite(s) ? s : 0);
        plerry(1, &x, &lo, &hi);
        plpoin(1, &x, &y, w[i].cls == INCOMPLETE ? 4 : 17);
    }
    comp_line(m, ax, which);
}

/* The alerts' labels in the track above the f panel: each in the first of NROWS rows where it
 * overlaps no label placed before (right of its line, or left of it), else its class alone,
 * else left out (counted in a note); a leader joins the label to its line. */
static void events(const struct msgs *m, const struct xaxis *ax, struct sa_box title)
{
    struct sa_box *placed = malloc((m->na + 1) * sizeof(*placed));
    if (!placed)
        return;
    size_t np = 0, missing = 0;
    placed[np++] = title;
    plschr(0, 0.75);
    double h = sa_text_h();
    for (size_t k = 0; k < m->na; k++) {
        const struct alert *a = &m->al[k];
        double px = VP_X0 + (xof(m, ax, a->seq) - ax->min) / (ax->max - ax->min) * (VP_X1 - VP_X0);
        char full[48];
        snprintf(full, sizeof(full), "%s %s", scd_decision_class_name(a->cls),
                 a->cleared ? "cleared" : "raised");
        const char *texts[2] = {full, scd_decision_class_name(a->cls)};
        int done = 0;
        for (int t = 0; t < 2 && !done; t++)
            for (int r = 0; r < NROWS && !done; r++)
                for (int side = 0; side < 2 && !done; side++) {
                    double y = TRACK_Y1 - 0.5 * h - (double)r * (TRACK_Y1 - TRACK_Y0) / NROWS;
                    double x = side ? px - 0.004 : px + 0.004, just = side ? 1.0 : 0.0;
                    struct sa_box b = sa_text_box(x, y, just, texts[t]);
                    int ok = b.x0 >= 0.005 && b.x1 <= 0.995;
                    for (size_t i = 0; i < np && ok; i++)
                        ok = !sa_box_overlap(b, placed[i]);
                    if (!ok)
                        continue;
                    plcol0(3 + (int)a->cls);
                    placed[np++] = sa_text(x, y, just, texts[t], "event");
                    PLFLT lx[2] = {px, px}, ly[2] = {TRACK_Y0 - 0.005, b.y1};
                    plvpor(0, 1, 0, 1);
                    plwind(0, 1, 0, 1);
                    pllsty(a->cleared ? 3 : 2);
                    plline(2, lx, ly);
                    pllsty(1);
                    done = 1;
                }
        missing += !done;
    }
    if (missing) { /* the note: in the title row right of the title, else left of it */
        char note[64];
        snprintf(note, sizeof(note), "%zu alert(s) unlabelled", missing);
        plcol0(1);
        int right = sa_text_box(0.995, 0.965, 1.0, note).x0 > title.x1;
        sa_text(right ? 0.995 : 0.005, 0.965, right ? 1.0 : 0.0, note, "event");
    }
    plschr(0, 1.0);
    free(placed);
}

/* One legend entry at (x, y): its sample (kind 0 marker of class c, 1 dashed line, 2 dotted
 * line, 3 grey band, 4 hollow marker, 5 shade, 6 line with open squares, 7 solid line), then
 * its text; returns the entry's right edge. */
static double entry(double x, double y, int kind, int col, const char *text, int draw)
{
    double sw = 0.03, w = sw + 0.006 + sa_text_w(text);
    if (!draw)
        return x + w;
    plvpor(0, 1, 0, 1);
    plwind(0, 1, 0, 1);
    plcol0(col);
    PLFLT px = x + 0.5 * sw, py = y;
    if (kind == 0 || kind == 4)
        plpoin(1, &px, &py, kind == 0 ? 17 : 4);
    else if (kind == 3) {
        PLFLT bx[4] = {x, x + sw, x + sw, x}, by[4] = {y - 0.008, y - 0.008, y + 0.008, y + 0.008};
        plfill(4, bx, by);
        plcol0(1);
        pllsty(2);
        pljoin(x, y, x + sw, y);
    } else if (kind == 5) {
        PLFLT bx[4] = {x, x + sw, x + sw, x}, by[4] = {y - 0.008, y - 0.008, y + 0.008, y + 0.008};
        plfill(4, bx, by);
    } else if (kind == 6 || kind == 7) {
        plwidth(kind == 6 ? 1.5 : 1.0);
        pljoin(x, y, x + sw, y);
        plwidth(1.0);
        plssym(0, 0.6);
        if (kind == 6)
            plpoin(1, &px, &py, 13);
        plssym(0, 1.0);
    } else {
        pllsty(kind == 1 ? 2 : 3);
        pljoin(x, y, x + sw, y);
    }
    pllsty(1);
    plcol0(kind == 3 || kind == 5 ? 1 : col);
    sa_text(x + sw + 0.006, y, 0.0, text, "legend");
    return x + w;
}

struct lentry {
    int kind, col;
    const char *text;
};

/* The legend: the classes that occur, the baseline and its band, the alert lines; with
 * compensation the compensated values, the shades that occur and the nodes with a temperature
 * (node_seen [SA_NCH]); entries in rows from the left, a new row where one would pass the
 * frame's right edge. */
static void legend(const struct msgs *m, const int *node_seen)
{
    int seen[SCD_DECISION_N_CLASSES + 1] = {0}, comp_seen[COMP_NO_INPUT + 1] = {0};
    for (size_t i = 0; i < m->nw; i++) {
        seen[m->w[i].cls] = 1;
        comp_seen[m->w[i].comp] = 1;
    }
    struct lentry e[SCD_DECISION_N_CLASSES + 8 + SA_NCH];
    int n = 0;
    for (int c = 0; c <= SCD_DECISION_N_CLASSES; c++)
        if (seen[c])
            e[n++] = (struct lentry){c == INCOMPLETE ? 4 : 0, 3 + c,
                                     c == INCOMPLETE
                                         ? "incomplete"
                                         : scd_decision_class_name((enum scd_decision_class)c)};
    e[n++] = (struct lentry){1, 1, "baseline mean"};
    e[n++] = (struct lentry){3, 2, "minimum change"};
    e[n++] = (struct lentry){1, 1, "alert raised"};
    e[n++] = (struct lentry){2, 1, "alert cleared"};
    if (m->comp) {
        e[n++] = (struct lentry){6, COL_COMP, "compensated"};
        if (comp_seen[COMP_TRAINING])
            e[n++] = (struct lentry){5, COL_TRAINING, "compensation training"};
        if (comp_seen[COMP_OUTSIDE])
            e[n++] = (struct lentry){5, COL_OUTSIDE, "outside training range"};
        static const char *const node[SA_NCH] = {"T at S1", "T at S2", "T at S3"};
        for (int k = 0; k < SA_NCH; k++)
            if (node_seen[k])
                e[n++] = (struct lentry){k == 2 ? 1 : 7, COL_NODE + k, node[k]};
    }
    plschr(0, 0.75);
    double gap = 0.025, row = 1.1 * sa_text_h();
    int rows = 1;
    double x = VP_X0;
    for (int i = 0; i < n; i++) { /* count the rows, then fill them from the top */
        if (x > VP_X0 && entry(x, 0, e[i].kind, e[i].col, e[i].text, 0) > VP_X1) {
            x = VP_X0;
            rows++;
        }
        x = entry(x, 0, e[i].kind, e[i].col, e[i].text, 0) + gap;
    }
    double y = 0.016 + (rows - 1) * row; /* three rows fit under the axis label */
    x = VP_X0;
    for (int i = 0; i < n; i++) {
        if (x > VP_X0 && entry(x, y, e[i].kind, e[i].col, e[i].text, 0) > VP_X1) {
            x = VP_X0;
            y -= row;
        }
        x = entry(x, y, e[i].kind, e[i].col, e[i].text, 1) + gap;
    }
    plschr(0, 1.0);
}

static void figure(const struct msgs *m, const struct scd_config *cfg)
{
    struct xaxis ax;
    set_xaxis(m, cfg, &ax);
    pladv(0);
    sa_layout_begin();
    plcol0(1);
    plschr(0, 0.9);
    struct sa_box title = sa_text(0.5, 0.965, 0.5,
                                  m->comp ? "f and MSR, measured and compensated; "
                                            "node temperatures"
                                          : "f and MSR per window: mean and segment standard "
                                            "deviation",
                                  "title");
    int node_seen[SA_NCH] = {0};
    panel(m, 0, cfg, &ax);
    panel(m, 1, cfg, &ax);
    if (m->comp)
        temp_panel(m, &ax, node_seen);
    plcol0(1);
    plschr(0, 0.9);
    const double(*py)[2] = panel_y[m->comp];
    sa_text_vert(0.025, 0.5 * (py[0][0] + py[0][1]), "f (Hz)", "axis");
    sa_text_vert(0.025, 0.5 * (py[1][0] + py[1][1]), "MSR = S1/S2", "axis");
    if (m->comp)
        sa_text_vert(0.025, 0.5 * (py[2][0] + py[2][1]), "T (degC)", "axis");
    sa_text(0.5 * (VP_X0 + VP_X1), xlabel_y[m->comp], 0.5, ax.label, "axis");
    events(m, &ax, title);
    legend(m, node_seen);
    sa_layout_end();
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
        plscmap0n(N_COLOURS); /* before the colours: it may reset the map */
        plscolbg(255, 255, 255);
        plscol0(1, 0, 0, 0);
        plscol0a(2, 170, 170, 170, 0.35);
        for (int i = 0; i < N_COLOURS - COL_COMP; i++)
            plscol0a(COL_COMP + i, extra_rgb[i][0], extra_rgb[i][1], extra_rgb[i][2],
                     extra_rgb[i][3] / 100.0);
        for (int i = 0; i <= SCD_DECISION_N_CLASSES; i++)
            plscol0(3 + i, class_rgb[i][0], class_rgb[i][1], class_rgb[i][2]);
        plinit();
        figure(&m, cfg);
        plend();
    }
    free(m.w);
    free(m.al);
    return rc;
}
