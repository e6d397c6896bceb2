/*
 * ives_file: inputs opened without blocking and read with a cap, outputs
 * written beside their target and renamed into place (ives_file.h).
 */
#include "ives_file.h"

#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

const char *ives_file_kind(unsigned mode)
{
    mode_t m = (mode_t)mode;
    if (S_ISFIFO(m)) return "a FIFO";
    if (S_ISCHR(m)) return "a character device";
    if (S_ISBLK(m)) return "a block device";
    if (S_ISDIR(m)) return "a folder";
    if (S_ISSOCK(m)) return "a socket";
    if (S_ISLNK(m)) return "a symbolic link";
    if (S_ISREG(m)) return "a regular file";
    return "not a regular file";
}

/* "gains file " before a verb, or nothing for the file itself. */
static const char *file_what(const char *what, char *buf, size_t len)
{
    snprintf(buf, len, "%s%s", what ? what : "", what ? " " : "");
    return buf;
}

static int file_refuse_kind(const char *path, const char *what, unsigned mode, struct ives_err *err)
{
    char w[96];
    return ives_err_set(err, "%s: %sis %s, not a regular file; refused (it could block, or never end)",
                        path, file_what(what, w, sizeof w), ives_file_kind(mode));
}

static int file_refuse_size(const char *path, const char *what, size_t max, struct ives_err *err)
{
    char w[96];
    return ives_err_set(err, "%s: %sis larger than %zu bytes (%zu MiB); refused", path,
                        file_what(what, w, sizeof w), max, max >> 20);
}

int ives_file_open_input(const char *path, const char *what, size_t max, struct ives_err *err)
{
    int fd = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0)
        return ives_err_set(err, "%s: cannot open%s%s: %s", path, what ? " " : "", what ? what : "",
                            strerror(errno));
    struct stat st;
    if (fstat(fd, &st) != 0) {
        ives_err_set(err, "%s: cannot stat%s%s: %s", path, what ? " " : "", what ? what : "", strerror(errno));
        goto out_close_fd;
    }
    if (!S_ISREG(st.st_mode)) {
        file_refuse_kind(path, what, (unsigned)st.st_mode, err);
        goto out_close_fd;
    }
    if ((unsigned long long)st.st_size > (unsigned long long)max) {
        file_refuse_size(path, what, max, err);
        goto out_close_fd;
    }
    /* a regular file never blocks; the flag only served the open */
    int fl = fcntl(fd, F_GETFL);
    if (fl < 0 || fcntl(fd, F_SETFL, fl & ~O_NONBLOCK) != 0) {
        ives_err_set(err, "%s: %s: %s", path, "fcntl", strerror(errno));
        goto out_close_fd;
    }
    return fd;
out_close_fd:
    close(fd);
    return -1;
}

int ives_file_read_input(const char *path, const char *what, size_t max, char **text, size_t *len,
                         struct ives_err *err)
{
    *text = NULL;
    *len = 0;
    int fd = ives_file_open_input(path, what, max, err);
    if (fd < 0)
        return -1;
    int rc = -1;
    struct stat st;
    size_t cap = fstat(fd, &st) == 0 ? (size_t)st.st_size + 1 : 4096;
    char *buf = malloc(cap + 1);
    if (!buf) {
        ives_err_set(err, "%s: out of memory reading it", path);
        goto out_close_fd;
    }
    size_t n = 0;
    for (;;) {
        if (n == cap) {
            /* it grew since fstat: one byte past max is enough to refuse it */
            if (cap > max) {
                file_refuse_size(path, what, max, err);
                goto out_free_buf;
            }
            size_t next = cap * 2 > max + 1 ? max + 1 : cap * 2;
            char *nb = realloc(buf, next + 1);
            if (!nb) {
                ives_err_set(err, "%s: out of memory reading it", path);
                goto out_free_buf;
            }
            buf = nb;
            cap = next;
        }
        ssize_t got = read(fd, buf + n, cap - n);
        if (got < 0 && errno == EINTR)
            continue;
        if (got < 0) {
            ives_err_set(err, "%s: cannot read: %s", path, strerror(errno));
            goto out_free_buf;
        }
        if (got == 0)
            break;
        n += (size_t)got;
    }
    if (n > max) {
        file_refuse_size(path, what, max, err);
        goto out_free_buf;
    }
    buf[n] = '\0';
    *text = buf;
    *len = n;
    buf = NULL;
    rc = 0;
out_free_buf:
    free(buf);
out_close_fd:
    close(fd);
    return rc;
}

int ives_file_check_input(const char *path, const char *what, struct ives_err *err)
{
    struct stat st;
    if (stat(path, &st) != 0)
        return 0;
    if (!S_ISREG(st.st_mode))
        return file_refuse_kind(path, what, (unsigned)st.st_mode, err);
    return 0;
}

int ives_file_check_not_input(const char *path, const char *opt, const struct ives_file_input *in, int n,
                              struct ives_err *err)
{
    struct stat out;
    /* absent: nothing to replace; any other failure is the output checks' to report */
    if (stat(path, &out) != 0)
        return 0;
    for (int i = 0; i < n; i++) {
        struct stat st;
        if (!in[i].path || !in[i].path[0] || stat(in[i].path, &st) != 0)
            continue;
        if (st.st_dev == out.st_dev && st.st_ino == out.st_ino) {
            int same = strcmp(in[i].path, path) == 0;
            return ives_err_set(err, "%s %s: is the run's input %s (same file%s%s); refused (an output never "
                                "replaces an input)", opt, path, in[i].what, same ? "" : " as ",
                                same ? "" : in[i].path);
        }
    }
    return 0;
}

int ives_file_close_stream(FILE *fp, const char *path, struct ives_err *err)
{
    /* a write that failed earlier, when fprintf flushed the buffer, left
     * only the error flag; the flush here meets the same cause again (a
     * full disk stays full) and says which */
    int failed = ferror(fp) != 0;
    errno = 0;
    if (fflush(fp) != 0)
        failed = 1;
    int e = errno;
    if (fclose(fp) != 0) {
        failed = 1;
        if (!e)
            e = errno;
    }
    if (!failed)
        return 0;
    return ives_err_set(err, "%s: write failed: %s", path, e ? strerror(e) : "an earlier write to it failed");
}

void ives_file_parent(const char *path, char *buf, size_t len)
{
    const char *slash = strrchr(path, '/');
    if (!slash) {
        snprintf(buf, len, ".");
    } else if (slash == path) {
        snprintf(buf, len, "/");
    } else {
        size_t n = (size_t)(slash - path);
        if (n >= len)
            n = len - 1;
        memcpy(buf, path, n);
        buf[n] = '\0';
    }
}

int ives_file_check_target(const char *path, const char *opt, struct ives_err *err)
{
    struct stat st;
    if (lstat(path, &st) != 0) {
        if (errno == ENOENT)
            return 0;
        return ives_err_set(err, "%s %s: cannot check it: %s", opt, path, strerror(errno));
    }
    if (!S_ISREG(st.st_mode))
        return ives_err_set(err, "%s %s: is %s; refused (results go to regular files only, and "
                            "a new file replaces the old one by rename)", opt, path,
                            ives_file_kind((unsigned)st.st_mode));
    return 0;
}

int ives_file_check_output(const char *path, const char *opt, struct ives_err *err)
{
    char dir[4096];
    if (path[0] == '\0')
        return ives_err_set(err, "%s: the path is empty", opt);
    if (strlen(path) >= sizeof ((struct ives_file_staged *)0)->path)
        return ives_err_set(err, "%s %s: path is too long", opt, path);
    ives_file_parent(path, dir, sizeof dir);
    if (access(dir, W_OK) != 0)
        return ives_err_set(err, "%s %s: cannot write into %s: %s", opt, path, dir, strerror(errno));
    return ives_file_check_target(path, opt, err);
}

int ives_file_write_all(int fd, const char *text, size_t len)
{
    size_t done = 0;
    while (done < len) {
        ssize_t w = write(fd, text + done, len - done);
        if (w < 0 && errno == EINTR)
            continue;
        if (w < 0)
            return -1;
        if (w == 0) {
            errno = ENOSPC;
            return -1;
        }
        done += (size_t)w;
    }
    return 0;
}

int ives_file_stage(struct ives_file_staged *f, const char *path, const char *opt, const char *text,
                    struct ives_err *err)
{
    memset(f, 0, sizeof *f);
    if (ives_file_check_output(path, opt, err) < 0)
        return -1;
    memcpy(f->path, path, strlen(path) + 1);
    snprintf(f->tmp, sizeof f->tmp, "%s.tmp%ld", path, (long)getpid());
    int fd = open(f->tmp, O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
    if (fd < 0) {
        ives_err_set(err, "%s %s: cannot write %s: %s", opt, path, f->tmp, strerror(errno));
        f->tmp[0] = '\0';
        return -1;
    }
    if (ives_file_write_all(fd, text, strlen(text)) < 0 || ives_file_write_all(fd, "\n", 1) < 0) {
        ives_err_set(err, "%s %s: write failed: %s", opt, path, strerror(errno));
        close(fd);
        ives_file_discard(f);
        return -1;
    }
    if (close(fd) != 0) {
        ives_err_set(err, "%s %s: write failed: %s", opt, path, strerror(errno));
        ives_file_discard(f);
        return -1;
    }
    return 0;
}

int ives_file_commit(struct ives_file_staged *f, const char *opt, struct ives_err *err)
{
    if (!f->tmp[0])
        return 0;
    /* what stood at the target may have changed while the run went on */
    if (ives_file_check_target(f->path, opt, err) < 0) {
        ives_file_discard(f);
        return -1;
    }
    if (rename(f->tmp, f->path) != 0) {
        ives_err_set(err, "%s %s: cannot write: %s", opt, f->path, strerror(errno));
        ives_file_discard(f);
        return -1;
    }
    f->tmp[0] = '\0';
    return 0;
}

void ives_file_discard(struct ives_file_staged *f)
{
    if (f->tmp[0])
        unlink(f->tmp);
    f->tmp[0] = '\0';
}

int ives_file_write(const char *path, const char *opt, const char *text, struct ives_err *err)
{
    struct ives_file_staged f;
    if (ives_file_stage(&f, path, opt, text, err) < 0)
        return -1;
    return ives_file_commit(&f, opt, err);
}

int ives_file_check_out_dir(const char *dir, const char *opt, struct ives_err *err)
{
    struct stat st;
    if (dir[0] == '\0')
        return ives_err_set(err, "%s: the path is empty", opt);
    if (lstat(dir, &st) != 0)
        return errno == ENOENT ? 0 : ives_err_set(err, "%s %s: cannot check it: %s", opt, dir, strerror(errno));
    if (S_ISLNK(st.st_mode))
        return ives_err_set(err, "%s %s: is a symbolic link; refused (name the folder itself)", opt, dir);
    if (!S_ISDIR(st.st_mode))
        return ives_err_set(err, "%s %s: is %s, not a folder", opt, dir, ives_file_kind((unsigned)st.st_mode));
    return 0;
}
