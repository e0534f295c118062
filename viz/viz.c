/* viz.c: the surface a picture is drawn on, by its file's extension, and
 * writing it out. */
#include "core/error.h"
#include "viz.h"
#ifdef CAIRO_HAS_SVG_SURFACE
#include <cairo-svg.h>
#endif
#include <ctype.h>
#include <string.h>

static const char *extension(const char *path)
{
    const char *dot = strrchr(path, '.'), *slash = strrchr(path, '/');
    return dot && (!slash || dot > slash) ? dot + 1 : "";
}

static int ext_is(const char *path, const char *ext)
{
    const char *e = extension(path);
    if (strlen(e) != strlen(ext))
        return 0;
    for (; *e; e++, ext++)
        if (tolower((unsigned char)*e) != *ext)
            return 0;
    return 1;
}

cairo_surface_t *tg_viz_surface(const char *path, int width, int height, tg_error *err)
{
    if (width < 16 || height < 16 || width > 20000 || height > 20000) {
        tg_error_set(err, TG_EINPUT, "%s: picture size %d x %d must be 16..20000 on each side", path,
             width, height);
        return NULL;
    }
    cairo_surface_t *s;
    if (ext_is(path, "png")) {
        s = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, width, height);
    } else if (ext_is(path, "svg")) {
#ifdef CAIRO_HAS_SVG_SURFACE
        s = cairo_svg_surface_create(path, width, height);
#else
        tg_error_set(err, TG_EINPUT, "%s: this cairo has no SVG surface; write a .png", path);
        return NULL;
#endif
    } else {
        tg_error_set(err, TG_EINPUT, "%s: the picture's name must end in .png or .svg", path);
        return NULL;
    }
    if (cairo_surface_status(s) != CAIRO_STATUS_SUCCESS) {
        tg_error_set(err, TG_EIO, "cannot write %s: %s", path,
             cairo_status_to_string(cairo_surface_status(s)));
        cairo_surface_destroy(s);
        return NULL;
    }
    return s;
}

tg_status tg_viz_finish(cairo_t *cr, cairo_surface_t *surf, const char *path, tg_error *err)
{
    cairo_status_t cs = cairo_status(cr);
    cairo_destroy(cr);
    if (cs != CAIRO_STATUS_SUCCESS) {
        cairo_surface_destroy(surf);
        return tg_error_set(err, TG_EIO, "drawing %s: %s", path, cairo_status_to_string(cs));
    }
    if (cairo_surface_get_type(surf) == CAIRO_SURFACE_TYPE_IMAGE) {
        cairo_surface_flush(surf);
        cs = cairo_surface_write_to_png(surf, path);
    } else {
        cairo_surface_finish(surf);
        cs = cairo_surface_status(surf);
    }
    cairo_surface_destroy(surf);
    if (cs != CAIRO_STATUS_SUCCESS)
        return tg_error_set(err, TG_EIO, "cannot write %s: %s", path, cairo_status_to_string(cs));
    return TG_OK;
}
