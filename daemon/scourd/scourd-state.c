/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* scourd: which state directory to use (scourd(8) "STATE DIRECTORY"). scourd never creates the
 * service's directory: systemd does (StateDirectory=), so that a trial run as root cannot leave a
 * /var/lib/scourd with a simulated baseline behind for a later scourd.service to pick up. */
#include "daemon/scourd/scourd.h"

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

static bool is_dir(const char *path)
{
    struct stat sb;
    return stat(path, &sb) == 0 && S_ISDIR(sb.st_mode);
}

/* path is dir itself or below it (by name, as configured) */
static bool is_below(const char *path, const char *dir)
{
    size_t n = strlen(dir);
    return strncmp(path, dir, n) == 0 && (path[n] == '\0' || path[n] == '/');
}

static int set_path(struct scourd_statedir *sd, const char *path, size_t len, const char *source)
{
    if (len == 0 || len >= sizeof(sd->path)) {
        scourd_log(LOG_ERR, "state: %s: the path must be 1 to %zu characters", source,
                   sizeof(sd->path) - 1);
        return -ENAMETOOLONG;
    }
    memcpy(sd->path, path, len);
    sd->path[len] = '\0';
    sd->source = source;
    return 0;
}

static int make_temporary(struct scourd_statedir *sd)
{
    const char *tmp = getenv("TMPDIR");
    if (!tmp || *tmp != '/' ||
        (size_t)snprintf(sd->path, sizeof(sd->path), "%s/scourd-replay-XXXXXX", tmp) >=
            sizeof(sd->path))
        snprintf(sd->path, sizeof(sd->path), "/tmp/scourd-replay-XXXXXX");
    if (!mkdtemp(sd->path)) {
        int r = -errno;
        scourd_log(LOG_ERR, "state: cannot create a temporary state directory %s: %s", sd->path,
                   strerror(-r));
        return r;
    }
    sd->source = "temporary";
    sd->temporary = true;
    return 0;
}

int scourd_statedir_pick(const struct scourd_opts *o, const struct scd_config *cfg,
                         struct scourd_statedir *ret)
{
    memset(ret, 0, sizeof(*ret));
    if (o->state_dir) {
        /* explicit: created if missing (its parent must exist) */
        int r = set_path(ret, o->state_dir, strlen(o->state_dir), "--state-dir");
        if (r < 0)
            return r;
        if (mkdir(ret->path, 0700) < 0 && errno != EEXIST) {
            r = -errno;
            scourd_log(LOG_ERR, "state: --state-dir %s: cannot create it: %s", ret->path,
                       strerror(-r));
            return r;
        }
        return 0;
    }
    const char *env = getenv("STATE_DIRECTORY");
    if (env && *env) /* systemd made it; several are separated by ':', the first is ours */
        return set_path(ret, env, strcspn(env, ":"), "$STATE_DIRECTORY");
    const char *conf = cfg->state.directory;
    struct scd_config def;
    scd_config_defaults(&def);
    bool service_dir = is_below(conf, def.state.directory);
    if (is_dir(conf) && !(o->replay && service_dir))
        return set_path(ret, conf, strlen(conf), "[state] directory");
    if (!o->replay) {
        scourd_log(LOG_ERR,
                   "state: the state directory %s does not exist and scourd does not create "
                   "it: run scourd under its unit (scourd.service, StateDirectory=), or pass "
                   "--state-dir DIR",
                   conf);
        return -ENOENT;
    }
    int r = make_temporary(ret);
    if (r < 0)
        return r;
    scourd_log(LOG_NOTICE,
               "state: %s %s, so this replay keeps its baseline, history and outbox in %s, "
               "removed at exit; pass --state-dir DIR to keep them",
               conf, service_dir && is_dir(conf) ? "is the service's" : "does not exist",
               ret->path);
    return 0;
}

void scourd_statedir_done(struct scourd_statedir *sd)
{
    if (!sd->temporary)
        return;
    /* flat: the state and the outbox create files only */
    DIR *d = opendir(sd->path);
    if (d) {
        struct dirent *de;
        while ((de = readdir(d)))
            if (strcmp(de->d_name, ".") != 0 && strcmp(de->d_name, "..") != 0 &&
                unlinkat(dirfd(d), de->d_name, 0) < 0)
                scourd_log(LOG_WARNING, "state: cannot remove %s/%s: %s", sd->path, de->d_name,
                           strerror(errno));
        closedir(d);
    }
    if (rmdir(sd->path) < 0)
        scourd_log(LOG_WARNING, "state: cannot remove the temporary directory %s: %s", sd->path,
                   strerror(errno));
    sd->temporary = false;
}
