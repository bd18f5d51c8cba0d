/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* The documentation generated from the config key table, and the SIGHUP merge.
 *
 * - etc/scourd.conf is exactly scd_config_write_template()'s output, and the key reference of
 *   daemon/scourd/scourd.conf.5 (between its "generated" markers) exactly
 *   scd_config_write_man_keys()'s: when the table changes and the files are not regenerated
 *   (`make gen-config`, which runs this test with SCOURWATCH_REGEN=1), this test fails.
 * - The template parses to the defaults with the table's shipped values (the gateway account
 *   keys) set (an independent check of the writer: it goes through the file parser) and names
 *   every key of the table once, each with a comment above it.
 * - Reload merge, against hand-worked expectations: a live key that changed in the file is
 *   applied and reported applied; a restart-only key that changed is kept and reported not
 *   applied; a command-line override of a key the file did not change is kept and not reported.
 * - Quoted values are refused with a message that says how to write them.
 * Comparisons are exact (text and integers).
 */
#include <errno.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "daemon/lib/scd_config.h"
#include "daemon/lib/scd_config_keys.h"
#include "daemon/lib/scd_mqtt_util.h"
#include "daemon/lib/scd_pipeline.h"

#define MAN_BEGIN ".\\\" BEGIN KEYS (generated from the key table by make gen-config)\n"
#define MAN_END   ".\\\" END KEYS\n"

static char *path_of(const char *rel)
{
    const char *top = getenv("SCOURWATCH_TOP");
    char *p = NULL;
    assert_true(asprintf(&p, "%s/%s", top && *top ? top : ".", rel) > 0);
    return p;
}

static char *slurp(const char *path)
{
    FILE *f = fopen(path, "r");
    if (!f)
        fail_msg("cannot open %s", path);
    char *buf = NULL;
    size_t len = 0;
    FILE *m = open_memstream(&buf, &len);
    int c;
    while ((c = fgetc(f)) != EOF)
        fputc(c, m);
    fclose(f);
    fclose(m);
    return buf;
}

static void spit(const char *path, const char *text)
{
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs(text, f);
    assert_int_equal(fclose(f), 0);
}

typedef int (*writer_fn)(FILE *f);

static char *generate(writer_fn w)
{
    char *buf = NULL;
    size_t len = 0;
    FILE *m = open_memstream(&buf, &len);
    assert_non_null(m);
    assert_int_equal(w(m), 0);
    assert_int_equal(fclose(m), 0);
    return buf;
}

static bool regen(void)
{
    const char *r = getenv("SCOURWATCH_REGEN");
    return r && strcmp(r, "1") == 0;
}

/* First differing line of a and b, for the failure message. */
static void report_diff(const char *what, const char *a, const char *b)
{
    unsigned line = 1;
    const char *p = a, *q = b;
    while (*p && *p == *q) {
        if (*p == '\n')
            line++;
        p++;
        q++;
    }
    fail_msg("%s differs from the key table at line %u (run `make gen-config`): file has "
             "'%.60s', table gives '%.60s'",
             what, line, p, q);
}

static void test_template_is_shipped_file(void **state)
{
    (void)state;
    char *path = path_of("etc/scourd.conf");
    char *gen = generate(scd_config_write_template);
    if (regen())
        spit(path, gen);
    char *file = slurp(path);
    if (strcmp(file, gen) != 0)
        report_diff("etc/scourd.conf", file, gen);
    free(file);
    free(gen);
    free(path);
}

static void test_man_keys_are_generated(void **state)
{
    (void)state;
    char *path = path_of("daemon/scourd/scourd.conf.5");
    char *page = slurp(path);
    char *b = strstr(page, MAN_BEGIN), *e = b ? strstr(b, MAN_END) : NULL;
    if (!b || !e)
        fail_msg("%s has no generated key reference between its markers", path);
    b += strlen(MAN_BEGIN);
    char *gen = generate(scd_config_write_man_keys);
    if (regen()) {
        char *out = NULL;
        assert_true(asprintf(&out, "%.*s%s%s", (int)(b - page), page, gen, e) > 0);
        spit(path, out);
        free(out);
    } else if ((size_t)(e - b) != strlen(gen) || strncmp(b, gen, (size_t)(e - b)) != 0) {
        *e = '\0';
        report_diff("the key reference of scourd.conf(5)", b, gen);
    }
    free(gen);
    free(page);
    free(path);
}

static void test_template_parses_to_defaults(void **state)
{
    (void)state;
    char *gen = generate(scd_config_write_template);
    struct scd_config a, d;
    char err[512];
    assert_int_equal(scd_config_parse_string(gen, "template", &a, err, sizeof(err)), 0);
    /* expected: the defaults, and each key with a shipped value set to it (through the parser) */
    char shipped[2048] = "[mqtt]\n";
    size_t len = strlen(shipped);
    for (size_t i = 0; i < scd_config_nkeys; i++)
        if (scd_config_keys[i].shipped) {
            assert_string_equal(scd_config_keys[i].section, "mqtt");
            len += (size_t)snprintf(shipped + len, sizeof(shipped) - len, "%s = %s\n",
                                    scd_config_keys[i].name, scd_config_keys[i].shipped);
        }
    assert_int_equal(scd_config_parse_string(shipped, "shipped", &d, err, sizeof(err)), 0);
    assert_true(scd_config_equal(&a, &d));
    struct scd_config defaults;
    scd_config_defaults(&defaults);
    assert_false(scd_config_equal(&a, &defaults)); /* the shipped keys differ */
    /* every key once, as an active line (point: documented only, no point by default) after a
     * comment line */
    for (size_t i = 0; i < scd_config_nkeys; i++) {
        const struct scd_config_key *k = &scd_config_keys[i];
        char pat[80];
        snprintf(pat, sizeof(pat), "\n%s =", k->name);
        const char *at = strstr(gen, pat);
        if (k->type == SCD_KT_CAL) {
            assert_null(at);
            continue;
        }
        if (!at)
            fail_msg("[%s] %s: not in the template", k->section, k->name);
        assert_true(at > gen && at[-1] != '\n'); /* the line before is not empty */
        const char *prev = at - 1;               /* end of the previous line */
        while (prev > gen && prev[-1] != '\n')
            prev--;
        assert_int_equal(prev[0], '#');
        assert_null(strstr(at + 1, pat)); /* once */
    }
    free(gen);
}

struct change {
    char key[40], old_value[40], new_value[40];
    bool applied;
};
struct changes {
    struct change c[8];
    size_t n;
};

static void on_change(void *ctx, const char *section, const char *key, const char *old_value,
                      const char *new_value, bool applied)
{
    struct changes *cs = ctx;
    assert_true(cs->n < 8);
    struct change *c = &cs->c[cs->n++];
    snprintf(c->key, sizeof(c->key), "[%s] %s", section, key);
    snprintf(c->old_value, sizeof(c->old_value), "%s", old_value);
    snprintf(c->new_value, sizeof(c->new_value), "%s", new_value);
    c->applied = applied;
}

static void test_reload_merge(void **state)
{
    (void)state;
    struct scd_config old_file, new_file, running, out;
    char err[512];
    assert_int_equal(
        scd_config_parse_string("[can]\ninterface = can0\n", "a.conf", &old_file, err, sizeof(err)),
        0);
    /* the file now changes one live key (alpha), one restart key (rcvbuf_bytes); the command
     * line made the interface can1 (not a change of the file: not reported) */
    assert_int_equal(scd_config_parse_string("[can]\ninterface = can0\nrcvbuf_bytes = 4096\n"
                                             "[decision]\nalpha = 0.05\n",
                                             "a.conf", &new_file, err, sizeof(err)),
                     0);
    running = old_file;
    strcpy(running.can.interface, "can1");
    struct changes cs = {0};
    assert_int_equal(scd_config_reload_merge(&old_file, &new_file, &running, &out, on_change, &cs),
                     2);
    assert_int_equal(cs.n, 2);
    assert_string_equal(cs.c[0].key, "[can] rcvbuf_bytes");
    assert_string_equal(cs.c[0].old_value, "2097152");
    assert_string_equal(cs.c[0].new_value, "4096");
    assert_false(cs.c[0].applied);
    assert_string_equal(cs.c[1].key, "[decision] alpha");
    assert_string_equal(cs.c[1].old_value, "0.01");
    assert_string_equal(cs.c[1].new_value, "0.05");
    assert_true(cs.c[1].applied);
    assert_int_equal(out.can.rcvbuf_bytes, 2097152); /* kept */
    assert_true(out.decision.alpha == 0.05);         /* applied */
    assert_string_equal(out.can.interface, "can1");  /* the override stays */
    /* nothing changed: nothing reported, running kept as it is (in place) */
    cs.n = 0;
    assert_int_equal(scd_config_reload_merge(&new_file, &new_file, &out, &out, on_change, &cs), 0);
    assert_int_equal(cs.n, 0);
    assert_string_equal(out.can.interface, "can1");
}

static void test_quotes_refused(void **state)
{
    (void)state;
    struct scd_config c;
    char err[512];
    assert_int_equal(
        scd_config_parse_string("[mqtt]\nhost = \"localhost\"\n", "q.conf", &c, err, sizeof(err)),
        -EINVAL);
    assert_string_equal(err, "q.conf:2: [mqtt] host: quoted value (quotes are not removed): "
                             "write host = localhost");
    assert_int_equal(
        scd_config_parse_string("[sensors]\ns1_name = 'S1'\n", "q.conf", &c, err, sizeof(err)),
        -EINVAL);
    assert_string_equal(err, "q.conf:2: [sensors] s1_name: quoted value (quotes are not removed): "
                             "write s1_name = S1");
    /* a quote inside a value is just a character */
    assert_int_equal(
        scd_config_parse_string("[sensors]\ns1_name = S1\"a\n", "q.conf", &c, err, sizeof(err)), 0);
    assert_string_equal(c.sensors[0].name, "S1\"a");
}

/* Keys that used to be parsed but read by nothing (welch_detrend) or not choosable (crossref)
 * reach the dsp parameters; the bridge_id limit is one number for the config and the
 * publisher: 56 characters, so "scourd-" + bridge_id (63) fits a client id. */
static void test_keys_reach_the_libraries(void **state)
{
    (void)state;
    struct scd_config c;
    char err[512];
    struct dsp_segment_params p;
    assert_int_equal(scd_config_parse_string("[analysis]\nwelch_detrend = false\n"
                                             "msr_estimator = crossref\n",
                                             "k.conf", &c, err, sizeof(err)),
                     0);
    scd_pipeline_dsp_params(&c, &p);
    assert_int_equal(p.detrend_mean, 0);
    assert_int_equal(p.estimator, DSP_MSR_CROSSREF);
    scd_config_defaults(&c);
    scd_pipeline_dsp_params(&c, &p);
    assert_int_equal(p.detrend_mean, 1);
    assert_int_equal(p.estimator, DSP_MSR_CROSS);

    char id56[57], id57[58], text[200];
    memset(id56, 'b', 56);
    id56[56] = '\0';
    memset(id57, 'b', 57);
    id57[57] = '\0';
    assert_true(scd_mqtt_bridge_id_ok(id56));
    assert_false(scd_mqtt_bridge_id_ok(id57));
    snprintf(text, sizeof(text), "[mqtt]\nbridge_id = %s\n", id56);
    assert_int_equal(scd_config_parse_string(text, "k.conf", &c, err, sizeof(err)), 0);
    assert_true(scd_mqtt_id_ok(c.mqtt.client_id));
    assert_int_equal(strlen(c.mqtt.client_id), 63);
    char want[80];
    snprintf(want, sizeof(want), "scourwatch/%s", id56);
    assert_string_equal(c.mqtt.base_topic, want);
    snprintf(text, sizeof(text), "[mqtt]\nbridge_id = %s\n", id57);
    assert_int_equal(scd_config_parse_string(text, "k.conf", &c, err, sizeof(err)), -EINVAL);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_template_is_shipped_file),
        cmocka_unit_test(test_man_keys_are_generated),
        cmocka_unit_test(test_template_parses_to_defaults),
        cmocka_unit_test(test_reload_merge),
        cmocka_unit_test(test_quotes_refused),
        cmocka_unit_test(test_keys_reach_the_libraries),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
