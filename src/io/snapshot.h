/* snapshot.h: writing VTK snapshots of a run (snapshot.c). */
#ifndef TG_SNAPSHOT_H
#define TG_SNAPSHOT_H

#include "bed/run.h"
#include <stddef.h>

/* VTK XML PolyData snapshots with a .pvd collection */
tg_status tg_snapshot_walls(tg_run *run, tg_error *err);  /* outdir/vessel.vtp */
tg_status tg_snapshot_write(tg_run *run, tg_error *err);  /* outdir/snapshots/... */


/* What the reader (viz/snapread.c) shares with the writer. */
int tg_snapshot_little_endian(void);
/* Value of attribute name in the tag text [p, end): copies it to out; -1 if absent. */
int tg_snapshot_tag_attr(const char *p, const char *end, const char *name, char *out, size_t len);
/* The whole file, NUL-terminated (malloc'ed), its length in *len; NULL with err. */
char *tg_snapshot_read_file(const char *path, size_t *len, tg_error *err);
/* The DataSet lines of a .pvd with their snapshot index (*out is malloc'ed). */
typedef struct tg_pvd_line {
    int index;
    char line[512];
} tg_pvd_line;
int tg_snapshot_pvd_entries(const char *text, tg_pvd_line **out);

#endif
