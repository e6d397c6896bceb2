/*
 * fuzz_replay: a main() for a fuzz harness built without libFuzzer (gcc,
 * the sanitizer build's CTest): feeds every file of the folders (or files)
 * it is given to LLVMFuzzerTestOneInput, once each. A missing folder is
 * skipped (a harness may have no crash yet); no input at all is a failure.
 */
#include <dirent.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

/* Feeds one file; 1 if fed, 0 if not a file, -1 on a read error. */
static int replay_file(const char *path)
{
    struct stat st;
    if (stat(path, &st) != 0 || !S_ISREG(st.st_mode))
        return 0;
    FILE *f = fopen(path, "rb");
    if (!f)
        return -1;
    uint8_t *buf = malloc((size_t)st.st_size ? (size_t)st.st_size : 1);
    size_t n = buf ? fread(buf, 1, (size_t)st.st_size, f) : 0;
    int bad = !buf || ferror(f) || n != (size_t)st.st_size;
    fclose(f);
    if (!bad)
        LLVMFuzzerTestOneInput(buf, n);
    free(buf);
    return bad ? -1 : 1;
}

int main(int argc, char **argv)
{
    int fed = 0;
    for (int i = 1; i < argc; i++) {
        DIR *d = opendir(argv[i]);
        if (!d) {
            int r = replay_file(argv[i]);
            if (r < 0) {
                fprintf(stderr, "fuzz_replay: %s: cannot read\n", argv[i]);
                return 1;
            }
            fed += r;
            continue;
        }
        struct dirent *e;
        while ((e = readdir(d)) != NULL) {
            if (e->d_name[0] == '.')
                continue;
            char path[4096];
            snprintf(path, sizeof path, "%s/%s", argv[i], e->d_name);
            int r = replay_file(path);
            if (r < 0) {
                fprintf(stderr, "fuzz_replay: %s: cannot read\n", path);
                closedir(d);
                return 1;
            }
            fed += r;
        }
        closedir(d);
    }
    printf("fuzz_replay: %d inputs replayed\n", fed);
    if (fed == 0) {
        fprintf(stderr, "fuzz_replay: no input found\n");
        return 1;
    }
    return 0;
}
