/* The Pareto front of (time, error) points: the settings worth choosing. */
#ifndef VL_ACCURACY_PARETO_H
#define VL_ACCURACY_PARETO_H

#include <stddef.h>

/*
 * Marks on_front[i] = 1 for every point that no other point dominates, 0 otherwise.
 * Point j dominates point i when j is no slower (time[j] <= time[i]) and no less
 * accurate (err[j] <= err[i]) and strictly better in at least one of the two. So of two
 * settings with the same error the slower one is off the front, and exact duplicates
 * both stay on it. Points with a non-finite time or error are never on the front and
 * dominate nothing. Returns the number of points on the front. O(n^2), n is small.
 */
size_t vl_acc_pareto(const double *time, const double *err, size_t n, unsigned char *on_front);

#endif
