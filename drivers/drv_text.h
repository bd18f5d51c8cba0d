/* SPDX-License-Identifier: Apache-2.0 */
/* SPDX-FileCopyrightText: 2026 The scourwatch authors */
/* drv_text: the one set of rules for numbers and durations written by people (command-line
 * options, scenario files, temperature specs, configuration values). Pure functions, no
 * allocation, independent of the program's locale.
 *
 * Rules, the same for every caller:
 *  - The whole text is the value: no leading or trailing blanks, nothing after the number
 *    (a caller that splits words does so first). An empty text is refused.
 *  - Decimal only, C locale: optional sign, digits with an optional '.', an optional exponent
 *    (e or E, optional sign, digits): "3", "-0.5", "+1e3", ".5", "2." are numbers; "0x10",
 *    "1,5", "inf", "nan", "1e", " 1", "1 " are not. The decimal separator is '.' whatever
 *    LC_NUMERIC says.
 *  - A real number must be finite: a value beyond the double range ("1e999") is -ERANGE, and so
 *    is one too small to be represented ("1e-400"); the name of a non-finite value ("nan",
 *    "inf", "infinity", in any case, optionally signed: the whole text) is -EDOM, so that a
 *    caller can say "not a finite number"; other malformed text is -EINVAL.
 *  - Integers: optional sign (a '-' only where the range allows negative values), digits only
 *    (no '.', no exponent), within the caller's [min, max], else -ERANGE. Hexadecimal only where
 *    the caller asks for it (DRV_TEXT_HEX, e.g. CAN identifiers): "0x" or "0X" and hex digits,
 *    no sign ("0x180", "0X7ff"; not "-0x1", "0x", "0x1g").
 *  - A list is one or more numbers separated by commas, blanks (spaces or tabs) allowed around
 *    each number: "0, 0.095, 1.42", "1,2,3"; an empty item ("1,,2", "1,", "") is refused.
 *  - A duration is a non-negative real number of seconds, optionally followed by a unit, with
 *    or without blanks (spaces or tabs) between: s or sec (seconds), min (60 s), h (3600 s),
 *    d (86400 s); "3600", "3600 s", "60min", "1.5 h", "2d". Units are lower case.
 * Results are written only on success (return 0, or a count).
 */
#ifndef DRV_TEXT_H
#define DRV_TEXT_H

#include <stddef.h>
#include <stdint.h>

/* A finite real number from text[0 .. len) (need not be NUL-terminated). 0, -EINVAL, -EDOM
 * (nan, inf), -ERANGE. */
int drv_text_double_n(const char *text, size_t len, double *ret);

/* The same for a NUL-terminated string. */
int drv_text_double(const char *s, double *ret);

/* A list of 1 .. max finite real numbers into vals[0 .. max). The count, or the first failing
 * item's -EINVAL, -EDOM or -ERANGE (-EINVAL also for more than max items); vals is written only
 * on success. */
int drv_text_double_list(const char *s, double *vals, size_t max);

/* A decimal integer in [min, max]. 0, -EINVAL (malformed), -ERANGE (out of the range). */
int drv_text_int(const char *s, long long min, long long max, long long *ret);

enum drv_text_flags {
    DRV_TEXT_HEX = 1 << 0, /* also "0x" followed by hex digits, no sign */
};

/* drv_text_int with the options of enum drv_text_flags (flags 0: drv_text_int). */
int drv_text_int_opt(const char *s, unsigned flags, long long min, long long max, long long *ret);

/* A decimal integer in [0, max] as unsigned 64 bits (seeds: the whole range). No sign at all.
 * 0, -EINVAL, -ERANGE. */
int drv_text_u64(const char *s, uint64_t max, uint64_t *ret);

/* A unit of a duration (the whole string: "s", "sec", "min", "h", "d") -> seconds per unit.
 * 0 or -EINVAL. */
int drv_text_duration_unit(const char *s, double *ret_s);

/* A duration (number, optional blanks, optional unit) -> seconds (>= 0, finite).
 * 0, -EINVAL (malformed, unknown unit, negative), -ERANGE (not finite). */
int drv_text_duration(const char *s, double *ret_s);

#endif
