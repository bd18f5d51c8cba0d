/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* scour-analyze: the plotting module, found and loaded when a plot is asked for
 * (scour-analyze.h, "the plotting module"). PLplot and the libraries it brings (12 of the
 * program's 26 shared objects) cost every run their loading, plot or not; with the figures in
 * a module, `scour-analyze --csv FILE` loads only what the analysis calls. */
#include <dlfcn.h>
#include <errno.h>
#include <limits.h>
#include <stdio.h>
#include <string.h>
#include <strings.h>
#include <unistd.h>

#include "daemon/analyze/scour-analyze.h"
#include "drivers/drv_version.h"

#ifndef SA_PLOT_MODULE
#error "SA_PLOT_MODULE (the module's path below the prefix) comes from the Makefile"
#endif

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

/* PREFIX/bin/scour-analyze -> PREFIX/SA_PLOT_MODULE into buf [n]. 0 or -errno. */
static int module_path(char *buf, size_t n)
{
    ssize_t len = readlink("/proc/self/exe", buf, n - 1);
    if (len < 0)
        return -errno;
    buf[len] = '\0';
    for (int up = 0; up < 2; up++) { /* the program's name, then its directory */
        char *slash = strrchr(buf, '/');
        if (!slash)
            return -ENOENT;
        *slash = '\0';
    }
    size_t used = strlen(buf);
    int w = snprintf(buf + used, n - used, "/%s", SA_PLOT_MODULE);
    return w < 0 || (size_t)w >= n - used ? -ENAMETOOLONG : 0;
}

int sa_plot_module_load(const struct sa_plot_module **ret, FILE *diag)
{
    static const struct sa_plot_module *loaded;
    if (loaded) {
        *ret = loaded;
        return 0;
    }
    char path[PATH_MAX];
    int err = module_path(path, sizeof(path));
    if (err < 0) {
        fprintf(diag, "scour-analyze: cannot find the plotting module (/proc/self/exe: %s)\n",
                strerror(-err));
        return err;
    }
    if (access(path, R_OK) != 0) {
        err = -errno;
        fprintf(diag, "scour-analyze: the plotting module %s: %s (make install puts it there)\n",
                path, strerror(-err));
        return err;
    }
    void *h = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!h) {
        fprintf(diag, "scour-analyze: the plotting module %s did not load: %s\n", path, dlerror());
        return -ELIBBAD;
    }
    const struct sa_plot_module *m = dlsym(h, "sa_plot_module");
    if (!m) {
        fprintf(diag, "scour-analyze: the plotting module %s has no sa_plot_module\n", path);
        dlclose(h);
        return -ELIBBAD;
    }
    /* size and version lead the struct in every build */
    if (m->size != sizeof(*m) || !m->version || strcmp(m->version, SCOURWATCH_VERSION) != 0) {
        fprintf(diag,
                "scour-analyze: the plotting module %s is from another build (version %s, %zu "
                "bytes; this program: %s, %zu)\n",
                path, m->version ? m->version : "?", m->size, SCOURWATCH_VERSION, sizeof(*m));
        dlclose(h);
        return -ELIBBAD;
    }
    loaded = m; /* never closed: the program's figures come from it until exit */
    *ret = m;
    return 0;
}
