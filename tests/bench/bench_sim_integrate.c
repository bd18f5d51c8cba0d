/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* Benchmark: 1000 s of ambient response at 100 Hz, three sensor channels, the full bridge model
 * (675 free DOFs, kd = 8): direct Wilson-theta and modal superposition (32 modes, batched
 * projection of the per-DOF load, and the covariance-equivalent modal load), wall and CPU time of
 * the integration, setup time, peak memory (ru_maxrss of a child process per case, so the cases do
 * not share a peak). The output is streamed (consumed into a checksum chunk by chunk), never
 * stored.
 *
 *   bench_sim_integrate [--seconds S] [--json]   the figures (text, or one JSON object)
 *   bench_sim_integrate --dump DIR               write the banded matrices and a check
 *                                                response for tests/bench/sim_wilson_scipy.py
 *
 * Targets (issue 3): direct <= 1 s, modal <= 0.1 s, >= 5x faster than the scipy baseline (that
 * comparison is made by bench_sim_integrate.sh), peak memory <= 64 MiB.
 */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "sim/sim_dyn.h"
#include "sim/sim_wilson.h"

static double clk(clockid_t id)
{
    struct timespec ts;
    clock_gettime(id, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

struct result {
    double setup_s, wall_s, cpu_s, checksum;
    long rss_kib;
    int ok;
};

static void run_case(enum sim_method meth, int equiv, double seconds, struct result *r)
{
    memset(r, 0, sizeof(*r));
    double w0 = clk(CLOCK_MONOTONIC);
    struct sim_model_params mp;
    sim_model_params_default(&mp);
    struct sim_model *m = NULL;
    if (sim_model_new(&mp, &m) < 0)
        return;
    struct sim_dyn_params p;
    sim_dyn_params_default(&p);
    p.method = meth;
    p.modal_equivalent = equiv;
    struct sim_dyn *d = NULL;
    if (sim_dyn_new(m, &p, &d) < 0)
        return;
    sim_dyn_set_load(d, SIM_LOAD_AMBIENT);
    r->setup_s = clk(CLOCK_MONOTONIC) - w0;
    long n = lround(seconds * p.fs);
    double acc[3 * 256], sum = 0;
    double t0 = clk(CLOCK_MONOTONIC), c0 = clk(CLOCK_PROCESS_CPUTIME_ID);
    for (long k = 0; k < n; k += 256) {
        long b = n - k < 256 ? n - k : 256;
        sim_dyn_advance(d, b, acc);
        for (long i = 0; i < 3 * b; i++)
            sum += acc[i] * acc[i];
    }
    r->wall_s = clk(CLOCK_MONOTONIC) - t0;
    r->cpu_s = clk(CLOCK_PROCESS_CPUTIME_ID) - c0;
    r->checksum = sqrt(sum / (3.0 * n));
    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    r->rss_kib = ru.ru_maxrss;
    r->ok = 1;
    sim_dyn_free(d);
    sim_model_free(m);
}

/* Each case in its own child: its peak RSS is its own. */
static int run_child(enum sim_method meth, int equiv, double seconds, struct result *r)
{
    int fds[2];
    if (pipe(fds) < 0)
        return -errno;
    pid_t pid = fork();
    if (pid < 0)
        return -errno;
    if (pid == 0) {
        close(fds[0]);
        struct result cr;
        run_case(meth, equiv, seconds, &cr);
        ssize_t w = write(fds[1], &cr, sizeof(cr));
        _exit(w == (ssize_t)sizeof(cr) ? 0 : 1);
    }
    close(fds[1]);
    ssize_t got = read(fds[0], r, sizeof(*r));
    close(fds[0]);
    int st;
    waitpid(pid, &st, 0);
    return got == (ssize_t)sizeof(*r) && r->ok ? 0 : -EIO;
}

static int write_file(const char *dir, const char *name, const void *p, size_t bytes)
{
    char path[4096];
    snprintf(path, sizeof(path), "%s/%s", dir, name);
    FILE *f = fopen(path, "wb");
    if (!f)
        return -errno;
    size_t w = fwrite(p, 1, bytes, f);
    return fclose(f) == 0 && w == bytes ? 0 : -EIO;
}

/* The matrices, and the C integrator's response to a deterministic load the python script
 * recomputes: r_i(step k) = 50 sin(0.37 i + 0.9 k) N on the ambient DOFs (k = 1 .. NCHECK). */
#define NCHECK 300
static int dump(const char *dir)
{
    mkdir(dir, 0755);
    struct sim_model_params mp;
    sim_model_params_default(&mp);
    struct sim_model *m = NULL;
    if (sim_model_new(&mp, &m) < 0)
        return -EINVAL;
    int n = sim_model_n(m), kd = sim_model_kd(m);
    double cm, ck;
    sim_model_rayleigh(m, &cm, &ck);
    const int *amb;
    int nl = sim_model_ambient_dofs(m, &amb);
    int sens[3];
    for (int s = 0; s < 3; s++)
        sens[s] = sim_model_sensor_dof(m, (enum sim_sensor)s);
    struct sim_wilson_params wp;
    sim_wilson_params_default(&wp);
    char meta[512];
    int len = snprintf(meta, sizeof(meta),
                       "n %d\nkd %d\nc_m %.17g\nc_k %.17g\ndt %.17g\ntheta %.17g\nnl %d\n"
                       "sensors %d %d %d\nncheck %d\n",
                       n, kd, cm, ck, wp.dt, wp.theta, nl, sens[0], sens[1], sens[2], NCHECK);
    int rc = write_file(dir, "meta.txt", meta, (size_t)len);
    size_t nb = sizeof(double) * (kd + 1) * n;
    if (rc == 0)
        rc = write_file(dir, "m_band.f64", sim_model_m_band(m), nb);
    if (rc == 0)
        rc = write_file(dir, "k_band.f64", sim_model_k_band(m), nb);
    if (rc == 0)
        rc = write_file(dir, "amb_dofs.i32", amb, sizeof(int) * nl);
    struct sim_wilson *w = NULL;
    double *r = calloc(n, sizeof(double)), *out = malloc(sizeof(double) * 3 * NCHECK);
    if (rc == 0 && r && out && sim_wilson_new(n, kd, &wp, &w) == 0 &&
        sim_wilson_set_system(w, sim_model_m_band(m), sim_model_k_band(m), cm, ck) == 0) {
        for (int k = 1; k <= NCHECK; k++) {
            for (int i = 0; i < nl; i++)
                r[amb[i]] = 50.0 * sin(0.37 * i + 0.9 * k);
            sim_wilson_step(w, r);
            for (int s = 0; s < 3; s++)
                out[3 * (k - 1) + s] = sim_wilson_a(w)[sens[s]];
        }
        rc = write_file(dir, "check_acc.f64", out, sizeof(double) * 3 * NCHECK);
    } else if (rc == 0) {
        rc = -ENOMEM;
    }
    sim_wilson_free(w);
    free(r);
    free(out);
    sim_model_free(m);
    return rc;
}

int main(int argc, char **argv)
{
    double seconds = 1000;
    int json = 0;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--dump") && i + 1 < argc) {
            int rc = dump(argv[++i]);
            if (rc < 0)
                fprintf(stderr, "bench_sim_integrate: dump: %s\n", strerror(-rc));
            return rc < 0;
        } else if (!strcmp(argv[i], "--seconds") && i + 1 < argc) {
            seconds = atof(argv[++i]);
        } else if (!strcmp(argv[i], "--json")) {
            json = 1;
        } else {
            fprintf(stderr, "usage: %s [--seconds S] [--json] | --dump DIR\n", argv[0]);
            return 2;
        }
    }
    if (!(seconds > 0))
        return 2;
    struct result rw = {0}, rm = {0}, re = {0};
    if (run_child(SIM_METHOD_WILSON, 0, seconds, &rw) < 0 ||
        run_child(SIM_METHOD_MODAL, 0, seconds, &rm) < 0 ||
        run_child(SIM_METHOD_MODAL, 1, seconds, &re) < 0) {
        fprintf(stderr, "bench_sim_integrate: a case failed\n");
        return 1;
    }
    double scale = 1000.0 / seconds;
    if (json) {
        printf("{\"seconds\": %g, \"wilson\": {\"setup_s\": %.4f, \"wall_s\": %.4f, \"cpu_s\": "
               "%.4f, \"rss_kib\": %ld, \"rms\": %.6e}, \"modal\": {\"setup_s\": %.4f, "
               "\"wall_s\": %.4f, \"cpu_s\": %.4f, \"rss_kib\": %ld, \"rms\": %.6e}, "
               "\"modal_equivalent\": {\"setup_s\": %.4f, \"wall_s\": %.4f, \"cpu_s\": %.4f, "
               "\"rss_kib\": %ld, \"rms\": %.6e}}\n",
               seconds, rw.setup_s, rw.wall_s, rw.cpu_s, rw.rss_kib, rw.checksum, rm.setup_s,
               rm.wall_s, rm.cpu_s, rm.rss_kib, rm.checksum, re.setup_s, re.wall_s, re.cpu_s,
               re.rss_kib, re.checksum);
        return 0;
    }
    printf("bridge response, %g s of ambient load at 100 Hz, 3 channels, 675 DOFs (kd 8)\n",
           seconds);
    printf("  %-22s %9s %9s %9s %10s  %s\n", "case", "setup s", "wall s", "cpu s", "peak MiB",
           "target (per 1000 s)");
    printf("  %-22s %9.3f %9.3f %9.3f %10.1f  wall <= 1 s: %s\n", "direct Wilson-theta", rw.setup_s,
           rw.wall_s, rw.cpu_s, rw.rss_kib / 1024.0, rw.wall_s * scale <= 1.0 ? "met" : "NOT met");
    printf("  %-22s %9.3f %9.3f %9.3f %10.1f  wall <= 0.1 s: %s\n", "modal (32 modes)", rm.setup_s,
           rm.wall_s, rm.cpu_s, rm.rss_kib / 1024.0, rm.wall_s * scale <= 0.1 ? "met" : "NOT met");
    printf("  %-22s %9.3f %9.3f %9.3f %10.1f  wall <= 0.1 s: %s\n", "modal, equivalent load",
           re.setup_s, re.wall_s, re.cpu_s, re.rss_kib / 1024.0,
           re.wall_s * scale <= 0.1 ? "met" : "NOT met");
    printf("  per step: direct %.2f us, modal %.2f us (wall); peak memory <= 64 MiB: %s\n",
           1e6 * rw.wall_s / (seconds * 100), 1e6 * rm.wall_s / (seconds * 100),
           rw.rss_kib <= 65536 && rm.rss_kib <= 65536 ? "met" : "NOT met");
    printf("  response RMS (all channels): direct %.4e, modal %.4e, equivalent %.4e m/s^2\n",
           rw.checksum, rm.checksum, re.checksum);
    return 0;
}
