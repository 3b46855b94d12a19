/* hs_kbload.c - see hs_kbload.h. */
#include "hs_kbload.h"

#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <spawn.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "hs_diag.h"
#include "hs_files.h"
#include "hs_kb.h"

extern char **environ;

static _Alignas(8) uint8_t g_image[HS_KB_MAX_IMAGE + 1u];

/* The generator to run (hs_kbload.h). */
static const char *generator(char *buf, size_t n)
{
    const char *env = getenv("ROBUTT_GEN");
    if (env != NULL && env[0] != '\0')
        return env;
    ssize_t k = readlink("/proc/self/exe", buf, n - 1u);
    if (k > 0) {
        buf[k] = '\0';
        char *slash = strrchr(buf, '/');
        if (slash != NULL) {
            *slash = '\0'; /* build/host */
            size_t used = strlen(buf);
            if (snprintf(buf + used, n - used, "/../../.venv/bin/robutt-gen") < (int)(n - used) &&
                access(buf, X_OK) == 0)
                return buf;
        }
    }
    return "robutt-gen";
}

/* robutt-gen pack dir -o out; its stderr (the base's errors) passes
 * through, its stdout (the "wrote" line) does not. The exit status, or -1
 * if it could not be started. */
static int run_pack(const char *gen, const char *dir, const char *out)
{
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
    char *argv[] = { (char *)gen, "pack", (char *)dir, "-o", (char *)out, NULL };
    pid_t pid;
    int rc = posix_spawnp(&pid, gen, &fa, NULL, argv, environ);
    posix_spawn_file_actions_destroy(&fa);
    if (rc != 0)
        return -1;
    int status = 0;
    while (waitpid(pid, &status, 0) < 0) {
        if (errno != EINTR)
            return -1;
    }
    if (WIFEXITED(status))
        return WEXITSTATUS(status) == 127 ? -1 : WEXITSTATUS(status); /* 127: the shell found no such program */
    return 128;
}

/* Read a whole image file into g_image: its length, or -1 (printed). */
static long read_image(const char *path)
{
    FILE *f = hs_open_input(path);
    if (f == NULL)
        return -1;
    size_t n = fread(g_image, 1, sizeof g_image, f);
    int bad = ferror(f);
    fclose(f);
    if (bad) {
        hs_diag_error(path, 0, "cannot read: %s", strerror(EIO));
        return -1;
    }
    if (n > HS_KB_MAX_IMAGE) {
        hs_diag_error(path, 0, "larger than %u bytes: not a knowledge image", (unsigned)HS_KB_MAX_IMAGE);
        return -1;
    }
    return (long)n;
}

int hs_kbload(const char *path)
{
    struct stat st;
    if (stat(path, &st) != 0) {
        hs_diag_error(path, 0, "cannot open: %s", strerror(errno));
        return -1;
    }
    long n;
    if (S_ISDIR(st.st_mode)) {
        const char *tmp = getenv("TMPDIR");
        char dir[PATH_MAX], out[PATH_MAX + 16], genbuf[PATH_MAX];
        if (snprintf(dir, sizeof dir, "%s/robutt-kb-XXXXXX", tmp != NULL && tmp[0] != '\0' ? tmp : "/tmp") >=
                (int)sizeof dir ||
            mkdtemp(dir) == NULL) {
            hs_diag_error(path, 0, "cannot make a temporary folder to pack the knowledge base in: %s", strerror(errno));
            return -1;
        }
        (void)snprintf(out, sizeof out, "%s/kb.rbk", dir);
        const char *gen = generator(genbuf, sizeof genbuf);
        int rc = run_pack(gen, path, out);
        n = -1;
        if (rc < 0)
            hs_diag_error(path, 0, "cannot run the generator '%s' to pack the knowledge base (set ROBUTT_GEN)", gen);
        else if (rc != 0)
            hs_diag_error(path, 0, "robutt-gen pack failed (exit %d): the knowledge base does not compile", rc);
        else
            n = read_image(out);
        (void)unlink(out);
        (void)rmdir(dir);
    } else {
        n = read_image(path);
    }
    if (n < 0)
        return -1;
    return hs_kb_use(g_image, (uint32_t)n, path) == RB_OK ? 0 : -1;
}
