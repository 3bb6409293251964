/* The Pareto front of (time, error) points; see accuracy_pareto.h for the definition. */
#include <math.h>
#include "accuracy_pareto.h"

static int usable(double t, double e)
{
    return isfinite(t) && isfinite(e);
}

static int dominates(double tj, double ej, double ti, double ei)
{
    return tj <= ti && ej <= ei && (tj < ti || ej < ei);
}

size_t vl_acc_pareto(const double *time, const double *err, size_t n, unsigned char *on_front)
{
    size_t count = 0;
    for (size_t i = 0; i < n; i++) {
        int front = usable(time[i], err[i]);
        for (size_t j = 0; j < n && front; j++)
            if (j != i && usable(time[j], err[j]) && dominates(time[j], err[j], time[i], err[i]))
                front = 0;
        on_front[i] = (unsigned char)front;
        count += (size_t)front;
    }
    return count;
}
