/* hs_files.c - see hs_files.h. */
#define _POSIX_C_SOURCE 200809L
#include "hs_files.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "hs_diag.h"

int hs_check_input(const char *path, int dirs_ok)
{
    struct stat st;
    if (stat(path, &st) != 0)
        return 0; /* the open reports it */
    if (S_ISDIR(st.st_mode) && !dirs_ok) {
        hs_diag_error(path, 0, "is a directory, not a file");
        return -1;
    }
    if (!S_ISDIR(st.st_mode) && !S_ISREG(st.st_mode)) {
        hs_diag_error(path, 0, "is not a regular file (a device, FIFO or socket cannot be read to its end)");
        return -1;
    }
    return 0;
}

FILE *hs_open_input(const char *path)
{
    if (hs_check_input(path, 0) != 0)
        return NULL;
    FILE *f = fopen(path, "rb");
    if (f == NULL) {
        hs_diag_error(path, 0, "cannot open: %s", strerror(errno));
        return NULL;
    }
    /* the path may have changed between stat and open: check what we got */
    struct stat st;
    if (fstat(fileno(f), &st) != 0 || !S_ISREG(st.st_mode)) {
        hs_diag_error(path, 0, "is not a regular file (a device, FIFO or socket cannot be read to its end)");
        fclose(f);
        return NULL;
    }
    return f;
}

int hs_same_file(const char *a, const char *b)
{
    struct stat sa, sb;
    if (a == NULL || b == NULL)
        return 0;
    if (stat(a, &sa) != 0 || stat(b, &sb) != 0)
        return strcmp(a, b) == 0; /* two outputs not yet created, same name */
    return sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
}

static void write_failed(hs_out_t *o, int err)
{
    if (!o->failed)
        hs_diag_error(o->path, 0, "cannot write: %s", strerror(err ? err : EIO));
    o->failed = 1;
}

rb_status_t hs_out_open(hs_out_t *o, const char *path)
{
    memset(o, 0, sizeof *o);
    o->path = path;
    struct stat st;
    if (stat(path, &st) == 0 && S_ISDIR(st.st_mode)) {
        hs_diag_error(path, 0, "cannot write: %s", strerror(EISDIR));
        o->failed = 1;
        return RB_ERR_IO;
    }
    if (stat(path, &st) == 0 && !S_ISREG(st.st_mode)) {
        o->f = fopen(path, "w"); /* a device or FIFO: no rename possible */
    } else if ((size_t)snprintf(o->tmp, sizeof o->tmp, "%s.tmpXXXXXX", path) < sizeof o->tmp) {
        int fd = mkstemp(o->tmp);
        if (fd >= 0) {
            (void)fchmod(fd, 0644);
            o->f = fdopen(fd, "w");
            if (o->f == NULL)
                (void)close(fd);
        }
    } else {
        errno = ENAMETOOLONG;
    }
    if (o->f == NULL) {
        int err = errno;
        if (o->tmp[0] != '\0')
            (void)unlink(o->tmp);
        o->tmp[0] = '\0';
        write_failed(o, err);
        return RB_ERR_IO;
    }
    return RB_OK;
}

rb_status_t hs_out_commit(hs_out_t *o)
{
    if (o->f == NULL)
        return o->failed ? RB_ERR_IO : RB_OK;
    errno = 0;
    if (fflush(o->f) != 0 || ferror(o->f))
        write_failed(o, errno);
    if (fclose(o->f) != 0)
        write_failed(o, errno);
    o->f = NULL;
    if (o->tmp[0] != '\0') {
        if (!o->failed && rename(o->tmp, o->path) != 0)
            write_failed(o, errno);
        if (o->failed)
            (void)unlink(o->tmp);
        o->tmp[0] = '\0';
    }
    return o->failed ? RB_ERR_IO : RB_OK;
}

void hs_out_abort(hs_out_t *o)
{
    if (o->f != NULL)
        (void)fclose(o->f);
    o->f = NULL;
    if (o->tmp[0] != '\0')
        (void)unlink(o->tmp);
    o->tmp[0] = '\0';
}

rb_status_t hs_write_file(const char *path, const void *buf, size_t len)
{
    hs_out_t o;
    if (hs_out_open(&o, path) != RB_OK)
        return RB_ERR_IO;
    if (len > 0u && fwrite(buf, 1, len, o.f) != len)
        write_failed(&o, errno);
    return hs_out_commit(&o);
}

rb_status_t hs_flush_stream(FILE *f, const char *name)
{
    static FILE *reported; /* one message per stream, however often it is flushed */
    errno = 0;
    if (fflush(f) != 0 || ferror(f)) {
        if (reported != f)
            hs_diag_error(name, 0, "cannot write: %s", strerror(errno ? errno : ENOSPC));
        reported = f;
        return RB_ERR_IO;
    }
    return RB_OK;
}
