/* Numbered file names: printf patterns that take one integer and nothing else. */
#include <ctype.h>
#include <string.h>
#include "vl_io.h"

int vl_int_pattern_count(const char *fmt)
{
    int conversions = 0;
    for (const char *p = fmt; *p; p++) {
        if (*p != '%')
            continue;
        if (p[1] == '%') {
            p++;
            continue;
        }
        p++;
        while (*p && strchr("-+ 0", *p))
            p++;
        for (int w = 0; isdigit((unsigned char)*p); p++)
            if (++w > 3)
                return -1;
        if (*p != 'd' && *p != 'i')
            return -1;
        conversions++;
    }
    return conversions;
}
