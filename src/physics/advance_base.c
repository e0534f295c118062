/* advance_base.c: the bodies' first half step in lanes (advance.h) for the baseline instruction set of the build (SSE2 on x86-64). */
#include "advance.h"

TG_ADVANCE_LEVEL(tg_advance_base)
