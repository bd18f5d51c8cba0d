/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* scd_depth: depth interval from a calibration curve with a band (scd_depth.h). */
#include "daemon/lib/scd_depth.h"

#include <errno.h>
#include <float.h>
#include <math.h>

/* The depth where the piecewise-linear g (increasing-ish, g[i] at depth[i]) first reaches u,
 * scanning from depth 0; -1 when it never does. */
static double first_reach(const double *depth, const double *g, size_t n, double u)
{
    if (g[0] >= u)
        return depth[0];
    for (size_t i = 1; i < n; i++)
        if (g[i] >= u) {
            double w = (u - g[i - 1]) / (g[i] - g[i - 1]);
            return depth[i - 1] + w * (depth[i] - depth[i - 1]);
        }
    return -1;
}

int scd_depth_interval(const double *depth, const double *col, const double *sd, size_t n,
                       double rel, double s, struct scd_depth_interval *ret)
{
    enum { NMAX = 64 };
    if (!depth || !col || !ret || n < 2 || n > NMAX || !isfinite(rel) || !(s >= 0) ||
        !isfinite(s) || col[0] == 0)
        return -EINVAL;
    /* u = sgn r increases with depth */
    double sgn = col[n - 1] / col[0] - 1.0 > 0.0 ? 1.0 : -1.0;
    double u = sgn * rel, up[NMAX], dn[NMAX];
    for (size_t i = 0; i < n; i++) {
        double ui = sgn * (col[i] / col[0] - 1.0);
        double sdi = sd ? sd[i] : 0.0;
        double w = SCD_DEPTH_Z * sqrt(sdi * sdi + s * s);
        up[i] = ui + w; /* the band's upper edge reaches u first: the shallowest depth */
        dn[i] = ui - w; /* the lower edge reaches it last: the deepest */
    }
    double lo = first_reach(depth, up, n, u), hi = first_reach(depth, dn, n, u);
    struct scd_depth_interval r = {0};
    r.lo_m = lo < 0 ? depth[n - 1] : lo;
    if (hi < 0) {
        r.hi_m = depth[n - 1];
        r.hi_beyond = true;
    } else {
        r.hi_m = hi;
    }
    if (r.hi_m < r.lo_m)
        r.hi_m = r.lo_m;
    *ret = r;
    return 0;
}

double scd_depth_rel_sd(double rel, double stat)
{
    if (fabs(stat) >= DBL_MAX)
        return 0.0;
    if (stat == 0)
        return NAN;
    return fabs(rel / stat);
}
