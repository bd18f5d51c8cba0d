/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* sim_output: CSV rows and protocol v1 framing. */
#include "sim/sim_output.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

int sim_csv_header(FILE *f)
{
    return fputs("t_s,s1_ms2,s2_ms2,s3_ms2\n", f) < 0 ? -EIO : 0;
}

int sim_csv_row(FILE *f, double t_s, const double acc[3])
{
    return fprintf(f, "%.6f,%.9e,%.9e,%.9e\n", t_s, acc[0], acc[1], acc[2]) < 0 ? -EIO : 0;
}

void sim_framer_params_default(struct sim_framer_params *ret)
{
    drv_proto_ids_default(&ret->ids);
    ret->scale = DRV_PROTO_SCALE_DEFAULT;
    ret->fs = 100.0;
    ret->per_frame = DRV_PROTO_CLASSIC_N;
    ret->status = 1;
}

struct sim_framer {
    struct sim_framer_params p;
    sim_frame_fn fn;
    void *ctx;
    int rate_code;
    long fs_samples; /* samples per status period */
    unsigned fill;   /* samples collected in the current frame */
    int32_t raw[3][DRV_PROTO_FD_MAX_N];
    uint32_t invalid[3];
    uint32_t first; /* index of the first sample of the current frame */
    int clip[3];
    int16_t temp[3]; /* temp_centi of the next status frames */
    double t_last;
    long samples, sframes, stframes, clipped;
};

int sim_framer_new(const struct sim_framer_params *p, sim_frame_fn fn, void *ctx,
                   struct sim_framer **ret)
{
    if (!ret || !p || !fn || drv_proto_ids_check(&p->ids) < 0 || p->ids.n_nodes < 3 ||
        !(p->scale > 0) || !isfinite(p->scale))
        return -EINVAL;
    int rc = drv_proto_rate_code(p->fs);
    if (rc < 0)
        return -EINVAL;
    if (p->per_frame != DRV_PROTO_CLASSIC_N && drv_proto_fd_len(p->per_frame) < 0)
        return -EINVAL;
    struct sim_framer *fr = calloc(1, sizeof(*fr));
    if (!fr)
        return -ENOMEM;
    fr->p = *p;
    fr->fn = fn;
    fr->ctx = ctx;
    fr->rate_code = rc;
    fr->fs_samples = lround(p->fs);
    for (int c = 0; c < 3; c++)
        fr->temp[c] = DRV_PROTO_TEMP_UNKNOWN;
    *ret = fr;
    return 0;
}

struct sim_framer *sim_framer_free(struct sim_framer *fr)
{
    free(fr);
    return NULL;
}

static int emit_samples(struct sim_framer *fr)
{
    for (int c = 0; c < 3; c++) {
        struct drv_proto_samples s;
        memset(&s, 0, sizeof(s));
        s.node = fr->p.ids.nodes[c];
        s.fd = fr->p.per_frame != DRV_PROTO_CLASSIC_N;
        s.index = fr->first;
        s.n = fr->p.per_frame;
        s.invalid = fr->invalid[c];
        memcpy(s.raw, fr->raw[c], sizeof(int32_t) * s.n);
        struct canfd_frame f;
        int rc = drv_proto_encode_samples(&fr->p.ids, &s, &f);
        if (rc == 0)
            rc = fr->fn(fr->ctx, &f, fr->t_last);
        if (rc < 0)
            return rc;
        fr->sframes++;
    }
    fr->fill = 0;
    memset(fr->invalid, 0, sizeof(fr->invalid));
    memset(fr->raw, 0, sizeof(fr->raw));
    return 3;
}

static int emit_status(struct sim_framer *fr)
{
    for (int c = 0; c < 3; c++) {
        struct drv_proto_status st = {
            .node = fr->p.ids.nodes[c],
            .counter = (uint32_t)fr->samples,
            .temp_centi = fr->temp[c],
            .flags = fr->clip[c] ? DRV_PROTO_ST_CLIP : 0,
            .rate_code = (uint8_t)fr->rate_code,
        };
        struct canfd_frame f;
        int rc = drv_proto_encode_status(&fr->p.ids, &st, &f);
        if (rc == 0)
            rc = fr->fn(fr->ctx, &f, fr->t_last);
        if (rc < 0)
            return rc;
        fr->clip[c] = 0;
        fr->stframes++;
    }
    return 3;
}

int sim_framer_set_temp(struct sim_framer *fr, int channel, int16_t temp_centi)
{
    if (!fr || channel < 0 || channel > 2)
        return -EINVAL;
    fr->temp[channel] = temp_centi;
    return 0;
}

int sim_framer_status_due(const struct sim_framer *fr)
{
    return fr->p.status && (fr->samples + 1) % fr->fs_samples == 0;
}

int sim_framer_push(struct sim_framer *fr, const double acc[3], double t_s)
{
    if (!fr || !acc)
        return -EINVAL;
    if (fr->fill == 0)
        fr->first = (uint32_t)fr->samples;
    for (int c = 0; c < 3; c++) {
        int32_t r;
        int rc = drv_proto_quantize(acc[c], fr->p.scale, &r);
        if (rc == -EDOM) { /* NaN: an invalid sample */
            fr->invalid[c] |= 1u << fr->fill;
            r = 0;
        } else if (rc < 0) {
            return rc;
        } else if (rc > 0) {
            fr->clip[c] = 1;
            fr->clipped++;
        }
        fr->raw[c][fr->fill] = r;
    }
    fr->fill++;
    fr->samples++;
    fr->t_last = t_s;
    int n = 0;
    if (fr->fill == fr->p.per_frame) {
        int rc = emit_samples(fr);
        if (rc < 0)
            return rc;
        n += rc;
    }
    if (fr->p.status && fr->samples % fr->fs_samples == 0) {
        /* a partial frame goes out first so the status counter never runs ahead of it */
        int rc = fr->fill ? emit_samples(fr) : 0;
        if (rc < 0)
            return rc;
        n += rc;
        rc = emit_status(fr);
        if (rc < 0)
            return rc;
        n += rc;
    }
    return n;
}

int sim_framer_flush(struct sim_framer *fr)
{
    if (!fr)
        return -EINVAL;
    if (fr->fill == 0)
        return 0;
    for (unsigned i = fr->fill; i < fr->p.per_frame; i++)
        for (int c = 0; c < 3; c++)
            fr->invalid[c] |= 1u << i;
    return emit_samples(fr);
}

void sim_framer_counts(const struct sim_framer *fr, long *ret_samples, long *ret_sample_frames,
                       long *ret_status_frames, long *ret_clipped)
{
    if (ret_samples)
        *ret_samples = fr->samples;
    if (ret_sample_frames)
        *ret_sample_frames = fr->sframes;
    if (ret_status_frames)
        *ret_status_frames = fr->stframes;
    if (ret_clipped)
        *ret_clipped = fr->clipped;
}
