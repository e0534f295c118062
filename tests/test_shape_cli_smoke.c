#include "check.h"
#include "tangle.h"
int main(void)
{
    tg_shape *s;
    tg_error err = {0};
    int st = tg_shape_create("u(2:6,90)", 0.015, 1760, &s, &err);
    CHECK("u(2:6,90) parses", st == TG_OK);
    if (st) { printf("%s\n", err.msg); return check_done(); }
    CHECK_REL("mass", s->mass, 8 * 4.0 / 3.0 * M_PI * pow(0.015, 3) * 1760, 1e-12);
    tg_shape_free(s);
    return check_done();
}
