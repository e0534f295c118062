/* snapshot.c: VTK snapshots for ParaView (being written). */
#include "run.h"

tg_status tg_snapshot_walls(tg_run *run, tg_error *err)
{
    (void)run;
    (void)err;
    return TG_OK;
}

tg_status tg_snapshot_write(tg_run *run, tg_error *err)
{
    (void)run;
    (void)err;
    return TG_OK;
}
