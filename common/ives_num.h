/*
 * ives_num: the one reader of numbers written as text (scenario values and
 * lists, --set, the CSV road, option values). strtod alone also reads
 * hexadecimal floats ("0x1p1" is 2), "inf", "infinity" and "nan", in any
 * case, and a scenario or a road must not mean something other than what a
 * reader of the file sees: only decimal numbers are numbers here.
 */
#ifndef IVES_NUM_H
#define IVES_NUM_H

/* The decimal number at the start of text ([+-] digits [. digits]
 * [(e|E) [+-] digits], with at least one digit before the exponent; no
 * leading space), its value into *v and *end just after it. Returns 0; or
 * -1 and *end = text when text does not start with one. errno is ERANGE
 * when the value overflows or underflows a double, as with strtod. */
int ives_num_scan(const char *text, const char **end, double *v);

/* Why text is refused as a number when it starts with what strtod would
 * take and this module does not: "is a hexadecimal number ...", "is not a
 * finite number" (inf, nan); NULL when it starts otherwise. */
const char *ives_num_refusal(const char *text);

/* The whole of text as a finite decimal number: 0, or -1 with *why ("is
 * empty", "is not a number", "is not a finite number", "is a hexadecimal
 * number ..."), for a message "value 'TEXT' WHY". */
int ives_num_parse(const char *text, double *v, const char **why);

#endif
