/*
 * ives_file: the named files a run reads and writes, opened so that a wrong
 * argument cannot hang, exhaust memory or overwrite something else.
 *
 * Inputs (scenario, gains JSON, CSV road) are opened O_RDONLY | O_NONBLOCK |
 * O_CLOEXEC, so that opening a FIFO returns at once, and must be regular
 * files (fstat): /dev/zero or a FIFO is refused rather than read forever.
 * Each is read whole with a size cap that its caller chooses.
 *
 * Outputs (--json, files moved into --out) go to regular files only: an
 * existing target that is a symlink, a device, a FIFO or a folder is
 * refused (lstat). A file is written next to its target (path.tmpPID,
 * created O_EXCL | O_NOFOLLOW) and renamed over it once complete, so a
 * reader never sees half a file and a failure leaves the old one.
 */
#ifndef IVES_FILE_H
#define IVES_FILE_H

#include <stddef.h>
#include <stdio.h>

#include "ives_err.h"

/* The largest input any loader reads (a CSV road's cap, road_model.h):
 * what a reader of every named file (the scenario hash) may read at most. */
#define IVES_FILE_INPUT_MAX ((size_t)64 * 1024 * 1024)

/* "a FIFO", "a character device", ... of a mode that is not a regular file. */
const char *ives_file_kind(unsigned mode);

/* Opens an input: what names it in messages ("gains file"; NULL: the file
 * itself). A regular file of at most max bytes, else -1 and err. Returns
 * the descriptor, blocking again (O_NONBLOCK cleared) for plain reads. */
int ives_file_open_input(const char *path, const char *what, size_t max, struct ives_err *err);

/* Reads a whole input: *text (NUL-terminated, *len bytes before the NUL,
 * freed by the caller). A file that grows past max while it is read is
 * refused as well: the cap holds whatever fstat said. */
int ives_file_read_input(const char *path, const char *what, size_t max, char **text, size_t *len,
                         struct ives_err *err);

/* Whether an input, if it exists, is a regular file (stat only, nothing is
 * opened): 0 when it is, or when it does not exist (its loader says so). */
int ives_file_check_input(const char *path, const char *what, struct ives_err *err);

/* One file a run reads, and what it is to the run in messages: "scenario
 * file", "case4.gains", ... */
struct ives_file_input {
    const char *path;
    char what[64];
};

/* Refuses an output that would replace one of the run's inputs: path (the
 * --json file, the --out folder or a file in it; opt names it) is the same
 * file as in[i], by device and inode, so another spelling of the path or a
 * hard link is caught too. 0 when it is none of them, or does not exist;
 * an input that does not exist is its loader's to report. */
int ives_file_check_not_input(const char *path, const char *opt, const struct ives_file_input *in, int n,
                              struct ives_err *err);

/* Closes an output stream written through stdio: -1 naming path and the
 * reason (strerror: "No space left on device") when a write to it failed,
 * in its buffer, in a flush or at the close. */
int ives_file_close_stream(FILE *fp, const char *path, struct ives_err *err);

/* The folder a path lives in ("." for a bare name, "/" at the root), into buf. */
void ives_file_parent(const char *path, char *buf, size_t len);

/* Checks an output before any work: path is absent or a regular file (not
 * a symlink), and its folder is writable. opt names it ("--json"). */
int ives_file_check_output(const char *path, const char *opt, struct ives_err *err);
/* The target alone: absent, or a regular file that is not a symlink. */
int ives_file_check_target(const char *path, const char *opt, struct ives_err *err);
/* Writes all of [text, text + len) to fd, again after EINTR; -1 with errno
 * (ENOSPC for a write of nothing). */
int ives_file_write_all(int fd, const char *text, size_t len);

/* A file written next to its target and renamed into place. */
struct ives_file_staged {
    char path[4096];
    char tmp[4096 + 32];   /* "" when nothing is staged */
};

/* Writes text and a final newline into path.tmpPID (a new file, never a
 * symlink's target), after the checks of ives_file_check_output. */
int ives_file_stage(struct ives_file_staged *f, const char *path, const char *opt, const char *text,
                    struct ives_err *err);
/* Checks the target again and renames the staged file over it. */
int ives_file_commit(struct ives_file_staged *f, const char *opt, struct ives_err *err);
/* Removes a staged file that was not committed (nothing if none). */
void ives_file_discard(struct ives_file_staged *f);

/* Stage and commit: text and a newline as the whole of path, atomically. */
int ives_file_write(const char *path, const char *opt, const char *text, struct ives_err *err);

/* Checks an output folder before any work: absent (it is created), or a
 * folder that is not a symlink. opt names it ("--out"). */
int ives_file_check_out_dir(const char *dir, const char *opt, struct ives_err *err);

#endif
