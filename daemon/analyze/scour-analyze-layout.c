/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* scour-analyze: text on the figures with its box known. PLplot draws text but does not say how
 * large it is (plstrl is internal), so the figures place their labels through these functions,
 * which estimate each text's box from the DejaVu Sans advance widths (cairo's default sans face)
 * at the current character height, draw the text, and keep the box; a figure can then move a
 * label that would overlap another (the event labels, the class legend). With the environment
 * variable SCOUR_ANALYZE_TEXT_BOXES=FILE each box is also written to FILE, one line per text:
 * "KIND X0 Y0 X1 Y1 TEXT", page fractions (0..1, origin bottom left); frames (the panels' plot
 * areas) are "frame" lines. tests/integration/test_plots.sh checks those lines and the PNG.
 * The detection study (tests/bench/bench_all_detection.c) includes this file. */
#include <math.h>
#include <plplot.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "daemon/analyze/scour-analyze.h"

static FILE *boxes;

/* Advance widths of DejaVu Sans, in em, for the printable ASCII characters (' ' .. '~'). */
static const double adv[95] = {
    0.318, 0.401, 0.460, 0.838, 0.636, 0.950, 0.780, 0.275, 0.390, 0.390, 0.500, 0.838,
    0.318, 0.361, 0.318, 0.337, 0.636, 0.636, 0.636, 0.636, 0.636, 0.636, 0.636, 0.636,
    0.636, 0.636, 0.337, 0.337, 0.838, 0.838, 0.838, 0.531, 1.000, 0.684, 0.686, 0.698,
    0.770, 0.632, 0.575, 0.775, 0.752, 0.295, 0.295, 0.656, 0.557, 0.863, 0.748, 0.787,
    0.603, 0.787, 0.695, 0.635, 0.611, 0.732, 0.684, 0.989, 0.685, 0.611, 0.685, 0.390,
    0.337, 0.390, 0.838, 0.500, 0.500, 0.613, 0.635, 0.550, 0.635, 0.615, 0.352, 0.635,
    0.634, 0.278, 0.278, 0.579, 0.278, 0.974, 0.634, 0.612, 0.635, 0.635, 0.411, 0.521,
    0.392, 0.634, 0.592, 0.818, 0.592, 0.592, 0.525, 0.636, 0.337, 0.636, 0.838};

/* The page in mm (one subpage, no margin), and mm per em of the current character height. */
static void page_mm(double *w, double *h)
{
    PLFLT x0, x1, y0, y1;
    plgspa(&x0, &x1, &y0, &y1);
    *w = x1 - x0;
    *h = y1 - y0;
}

static double em_mm(void)
{
    PLFLT def, ht;
    plgchr(&def, &ht);
    return SA_EM_PER_HT * ht;
}

double sa_text_w(const char *text)
{
    double em = 0.0, scale = 1.0, w, h;
    for (const char *p = text; *p; p++) {
        if (p[0] == '#' && p[1] && strchr("ud", p[1])) { /* PLplot's super/subscript escapes */
            scale = p[1] == 'u' ? scale * 0.8 : scale / 0.8;
            p++;
            continue;
        }
        unsigned char c = (unsigned char)*p;
        em += scale * (c >= ' ' && c <= '~' ? adv[c - ' '] : 0.65);
    }
    page_mm(&w, &h);
    return em * em_mm() / w;
}

double sa_text_h(void)
{
    double w, h;
    page_mm(&w, &h);
    return SA_LINE_PER_EM * em_mm() / h;
}

void sa_layout_begin(void)
{
    const char *path = getenv("SCOUR_ANALYZE_TEXT_BOXES");
    if (boxes)
        fclose(boxes);
    boxes = path && *path ? fopen(path, "w") : NULL;
}

void sa_layout_end(void)
{
    if (boxes)
        fclose(boxes);
    boxes = NULL;
}

static void record(const char *kind, struct sa_box b, const char *text)
{
    if (boxes)
        fprintf(boxes, "%s %.4f %.4f %.4f %.4f %s\n", kind, b.x0, b.y0, b.x1, b.y1, text);
}

struct sa_box sa_text_box(double x, double y, double just, const char *text)
{
    double w = sa_text_w(text), h = sa_text_h();
    double up = strstr(text, "#u") ? 0.4 / SA_LINE_PER_EM * h : 0.0;
    return (struct sa_box){x - just * w, y - 0.5 * h, x + (1.0 - just) * w, y + 0.5 * h + up};
}

/* plptex in page fractions, the caller's viewport and window kept. */
static void page_ptex(double x, double y, double dx, double dy, double just, const char *text)
{
    PLFLT vx0, vx1, vy0, vy1, wx0, wx1, wy0, wy1;
    plgvpd(&vx0, &vx1, &vy0, &vy1);
    plgvpw(&wx0, &wx1, &wy0, &wy1);
    plvpor(0.0, 1.0, 0.0, 1.0);
    plwind(0.0, 1.0, 0.0, 1.0);
    plptex(x, y, dx, dy, just, text);
    if (vx1 > vx0 && vy1 > vy0 && wx1 != wx0 && wy1 != wy0) {
        plvpor(vx0, vx1, vy0, vy1);
        plwind(wx0, wx1, wy0, wy1);
    }
}

struct sa_box sa_text(double x, double y, double just, const char *text, const char *kind)
{
    page_ptex(x, y, 1.0, 0.0, just, text);
    struct sa_box b = sa_text_box(x, y, just, text);
    record(kind, b, text);
    return b;
}

struct sa_box sa_text_vert(double x, double y, const char *text, const char *kind)
{
    page_ptex(x, y, 0.0, 1.0, 0.5, text);
    double pw, ph;
    page_mm(&pw, &ph);
    double len = sa_text_w(text) * pw / ph, th = sa_text_h() * ph / pw;
    double up = strstr(text, "#u") ? 0.4 / SA_LINE_PER_EM * th : 0.0; /* superscripts: left */
    struct sa_box b = {x - 0.5 * th - up, y - 0.5 * len, x + 0.5 * th, y + 0.5 * len};
    record(kind, b, text);
    return b;
}

void sa_frame(const char *name)
{
    PLFLT x0, x1, y0, y1;
    plgvpd(&x0, &x1, &y0, &y1);
    record("frame", (struct sa_box){x0, y0, x1, y1}, name);
}

void sa_world_to_page(double wx, double wy, double *ret_x, double *ret_y)
{
    PLFLT vx0, vx1, vy0, vy1, wx0, wx1, wy0, wy1;
    plgvpd(&vx0, &vx1, &vy0, &vy1);
    plgvpw(&wx0, &wx1, &wy0, &wy1);
    *ret_x = vx0 + (wx - wx0) / (wx1 - wx0) * (vx1 - vx0);
    *ret_y = vy0 + (wy - wy0) / (wy1 - wy0) * (vy1 - vy0);
}

int sa_box_overlap(struct sa_box a, struct sa_box b)
{
    return a.x0 < b.x1 && b.x0 < a.x1 && a.y0 < b.y1 && b.y0 < a.y1;
}
