/* error.h: filling a tg_error. */
#ifndef TG_ERROR_H
#define TG_ERROR_H

#include "tangle.h"

/* Sets err (if not NULL) and returns code. */
tg_status tg_error_set(tg_error *err, tg_status code, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

#endif
