/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* scd_decision_names: the names of classes, tests, severities, events and depth sources, and
 * their parsing (one table each; scd_decision.h). */
#include "daemon/lib/scd_decision.h"

#include <errno.h>
#include <string.h>

static const char *const class_names[SCD_DECISION_N_CLASSES] = {
    "normal", "scour", "warming", "refilling", "cooling", "indeterminate", "invalid", "baseline",
};

const char *scd_decision_class_reference(const struct scd_decision_result *d)
{
    if (d->cls == SCD_DECISION_BASELINE || d->cls == SCD_DECISION_INVALID)
        return "none";
    return d->cls != d->cls_baseline ? "scoured_state" : "baseline";
}

const char *scd_decision_class_name(enum scd_decision_class cls)
{
    if ((int)cls < 0 || (int)cls >= SCD_DECISION_N_CLASSES)
        return "unknown";
    return class_names[cls];
}

int scd_decision_class_from_name(const char *name, enum scd_decision_class *ret)
{
    if (!name)
        return -EINVAL;
    for (int i = 0; i < SCD_DECISION_N_CLASSES; i++)
        if (strcmp(name, class_names[i]) == 0) {
            *ret = (enum scd_decision_class)i;
            return 0;
        }
    return -EINVAL;
}

const char *scd_decision_test_name(enum scd_decision_test test)
{
    return test == SCD_DECISION_TEST_KSIGMA  ? "ksigma"
           : test == SCD_DECISION_TEST_TTEST ? "ttest"
                                             : "unknown";
}

int scd_decision_test_from_name(const char *name, enum scd_decision_test *ret)
{
    if (!name)
        return -EINVAL;
    if (strcmp(name, "ksigma") == 0)
        *ret = SCD_DECISION_TEST_KSIGMA;
    else if (strcmp(name, "ttest") == 0)
        *ret = SCD_DECISION_TEST_TTEST;
    else
        return -EINVAL;
    return 0;
}

const char *scd_decision_severity_name(enum scd_decision_severity sev)
{
    switch (sev) {
    case SCD_DECISION_SEV_INFO:
        return "info";
    case SCD_DECISION_SEV_WARNING:
        return "warning";
    case SCD_DECISION_SEV_CRITICAL:
        return "critical";
    }
    return "unknown";
}

const char *scd_decision_event_name(enum scd_decision_event_type type)
{
    switch (type) {
    case SCD_DECISION_EV_RAISED:
        return "raised";
    case SCD_DECISION_EV_UPDATED:
        return "updated";
    case SCD_DECISION_EV_CLEARED:
        return "cleared";
    }
    return "unknown";
}

const char *scd_decision_depth_source_name(enum scd_decision_depth_source src)
{
    switch (src) {
    case SCD_DECISION_DEPTH_NONE:
        return "none";
    case SCD_DECISION_DEPTH_MSR:
        return "msr";
    case SCD_DECISION_DEPTH_F:
        return "f";
    }
    return "unknown";
}
