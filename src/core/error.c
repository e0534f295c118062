/* error.c: filling a tg_error. */
#include "error.h"
#include <stdarg.h>
#include <stdio.h>

tg_status tg_error_set(tg_error *err, tg_status code, const char *fmt, ...)
{
    if (err) {
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(err->msg, sizeof err->msg, fmt, ap);
        va_end(ap);
        err->code = code;
    }
    return code;
}
