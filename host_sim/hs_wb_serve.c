/* hs_wb_serve.c - see hs_wb_serve.h. */
#define _POSIX_C_SOURCE 200809L
#include "hs_wb_serve.h"

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <signal.h>
#include <spawn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "hs_diag.h"
#include "hs_kb.h"
#include "hs_wb_http.h"
#include "hs_wb_json.h"
#include "hs_wb_live.h"
#include "hs_wb_page.h"
#include "robutt_kb.h"
#include "robutt_robot.h"

extern char **environ;

#define SERVE_DEFAULT_PORT 8017u
#define KB_POLL_MS 500
#define CHECK_MAX 16384u

typedef struct {
    const char *scenario_path;
    const char *kb_dir;
    unsigned port;
    char exe[PATH_MAX];       /* this binary, for `run` and for the restart after a rebuild */
    char tmp[PATH_MAX];       /* private temporary folder */
    char **argv;              /* to restart with */
    hs_scenario_t sc;
    unsigned long long kb_sig0, kb_sig; /* the KB files' state at start, last seen */
    int kb_checked;           /* 1: kb_errors describes kb_sig */
    char kb_errors[CHECK_MAX];/* robutt-gen check's file:line: error: lines, "" if none */
    int lfd;
} serve_t;

static serve_t g_sv;
static hs_http_req_t g_req;
static hs_live_req_t g_live;
static hs_scenario_t g_run_sc;

/* ---- subprocesses ------------------------------------------------------ */

/* Run argv with stdout and stderr into out_path; the exit status, or -1. */
static int spawn_wait(char *const argv[], const char *out_path)
{
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, out_path, O_WRONLY | O_CREAT | O_TRUNC, 0600);
    posix_spawn_file_actions_adddup2(&fa, 1, 2);
    posix_spawn_file_actions_addclose(&fa, g_sv.lfd);
    pid_t pid;
    int rc = posix_spawnp(&pid, argv[0], &fa, NULL, argv, environ);
    posix_spawn_file_actions_destroy(&fa);
    if (rc != 0)
        return -1;
    int st = 0;
    while (waitpid(pid, &st, 0) < 0)
        if (errno != EINTR)
            return -1;
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

/* The whole of a file, NUL-terminated (malloc'd: host only), or NULL. */
static char *slurp(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    if (f == NULL)
        return NULL;
    char *buf = NULL;
    size_t cap = 0, n = 0;
    for (;;) {
        if (n + 65536u + 1u > cap) {
            cap = cap ? cap * 2u : 262144u;
            char *nb = realloc(buf, cap);
            if (nb == NULL) {
                free(buf);
                fclose(f);
                return NULL;
            }
            buf = nb;
        }
        size_t k = fread(buf + n, 1, 65536u, f);
        n += k;
        if (k == 0)
            break;
    }
    fclose(f);
    buf[n] = '\0';
    *len = n;
    return buf;
}

/* `robutt-sim run SCENARIO --html` in a child; the run JSON (mode "live")
 * in *json (malloc'd), or NULL with the child's messages in answer. */
static char *run_json(const char *scenario, size_t *len, char *answer, size_t answer_size)
{
    char page[PATH_MAX + 16], log[PATH_MAX + 16];
    (void)snprintf(page, sizeof page, "%s/run.html", g_sv.tmp);
    (void)snprintf(log, sizeof log, "%s/run.log", g_sv.tmp);
    char *argv[] = { g_sv.exe, "run", (char *)scenario, "--html", page, "--quiet", NULL };
    int rc = spawn_wait(argv, log);
    size_t n = 0;
    char *text = NULL;
    if (rc >= 0 && rc != 1 && rc != 2)
        text = slurp(page, &n);
    (void)remove(page);
    if (text == NULL) {
        size_t ln = 0;
        char *l = slurp(log, &ln);
        (void)snprintf(answer, answer_size, "%s", l != NULL && ln > 0 ? l : "the run failed");
        free(l);
        return NULL;
    }
    /* the JSON is what stands between the page's head and tail */
    static const char open_tag[] = "<script type=\"application/json\" id=\"robutt-run\">";
    static const char mode_run[] = "{\"format\":1,\"mode\":\"run\"";
    char *a = strstr(text, open_tag);
    char *b = a != NULL ? strstr(a, "</script>") : NULL;
    if (b == NULL || strncmp(a + sizeof open_tag - 1, mode_run, sizeof mode_run - 1) != 0) {
        free(text);
        (void)snprintf(answer, answer_size, "the run wrote no page");
        return NULL;
    }
    a += sizeof open_tag - 1;
    /* {"format":1,"mode":"run" becomes {"format":1,"mode":"live" (one byte longer) */
    size_t body = (size_t)(b - a);
    char *json = malloc(body + 2u);
    if (json == NULL) {
        free(text);
        (void)snprintf(answer, answer_size, "out of memory");
        return NULL;
    }
    static const char mode_live[] = "{\"format\":1,\"mode\":\"live\"";
    memcpy(json, mode_live, sizeof mode_live - 1);
    memcpy(json + sizeof mode_live - 1, a + sizeof mode_run - 1, body - (sizeof mode_run - 1));
    *len = body + 1u;
    json[*len] = '\0';
    free(text);
    return json;
}

/* ---- the knowledge base on disk ---------------------------------------- */

static unsigned long long kb_signature(const char *dir)
{
    unsigned long long h = 1469598103934665603ull;
    DIR *d = opendir(dir);
    if (d == NULL)
        return 0;
    for (struct dirent *e = readdir(d); e != NULL; e = readdir(d)) {
        size_t n = strlen(e->d_name);
        if (n < 4 || strcmp(e->d_name + n - 4, ".xml") != 0)
            continue;
        char path[PATH_MAX];
        struct stat st;
        if ((size_t)snprintf(path, sizeof path, "%s/%s", dir, e->d_name) >= sizeof path || stat(path, &st) != 0)
            continue;
        unsigned long long v = (unsigned long long)st.st_mtim.tv_sec * 1000000007ull ^
                               (unsigned long long)st.st_mtim.tv_nsec ^ ((unsigned long long)st.st_size << 40);
        for (size_t i = 0; i < n; i++)
            v = v * 131u + (unsigned char)e->d_name[i];
        h += v * 0x9E3779B97F4A7C15ull; /* order-free: readdir's order is not fixed */
    }
    closedir(d);
    return h;
}

/* robutt-gen check on the KB: its error lines into kb_errors. */
static void kb_check(void)
{
    char log[PATH_MAX + 16];
    (void)snprintf(log, sizeof log, "%s/check.log", g_sv.tmp);
    const char *gen = getenv("ROBUTT_GEN");
    char *argv[] = { (char *)(gen != NULL ? gen : ".venv/bin/robutt-gen"), "check", (char *)g_sv.kb_dir, NULL };
    int rc = spawn_wait(argv, log);
    g_sv.kb_errors[0] = '\0';
    if (rc == 0)
        return;
    size_t n = 0, k = 0;
    char *text = slurp(log, &n);
    if (rc < 0 || text == NULL) {
        (void)snprintf(g_sv.kb_errors, sizeof g_sv.kb_errors, "%s: cannot run robutt-gen check (set ROBUTT_GEN)",
                       argv[0]);
        free(text);
        return;
    }
    for (char *line = strtok(text, "\n"); line != NULL; line = strtok(NULL, "\n")) {
        if (strstr(line, ": error: ") == NULL && strncmp(line, "robutt-gen:", 11) != 0)
            continue;
        int w = snprintf(g_sv.kb_errors + k, sizeof g_sv.kb_errors - k, "%s\n", line);
        if (w < 0 || (size_t)w >= sizeof g_sv.kb_errors - k)
            break;
        k += (size_t)w;
    }
    if (k == 0)
        (void)snprintf(g_sv.kb_errors, sizeof g_sv.kb_errors, "robutt-gen check failed (exit %d)", rc);
    free(text);
}

static void kb_poll(void)
{
    unsigned long long s = kb_signature(g_sv.kb_dir);
    if (g_sv.kb_checked && s == g_sv.kb_sig)
        return;
    g_sv.kb_sig = s;
    kb_check();
    g_sv.kb_checked = 1;
}

/* ---- answers ------------------------------------------------------------ */

static void answer_memstream(int fd, char *buf, size_t len, const char *type)
{
    hs_http_answer(fd, 200, type, buf, len);
    free(buf);
}

static void api_kb(int fd)
{
    kb_poll();
    char *buf = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&buf, &len);
    if (f == NULL) {
        hs_http_error(fd, 500, "out of memory");
        return;
    }
    fprintf(f, "{\"changed\":%s,\"errors\":", g_sv.kb_sig != g_sv.kb_sig0 ? "true" : "false");
    hs_wb_json_str(f, g_sv.kb_errors[0] ? g_sv.kb_errors : NULL);
    fprintf(f, ",\"kb\":");
    hs_wb_json_str(f, g_sv.kb_dir);
    fprintf(f, ",\"fingerprint\":\"%s\"}", hs_kb_fingerprint());
    fclose(f);
    answer_memstream(fd, buf, len, "application/json");
}

static void api_eval(int fd)
{
    const char *answer = NULL;
    if (hs_live_parse(g_req.body, &g_sv.sc, &g_live, &answer) != 0) {
        hs_http_error(fd, 400, answer);
        return;
    }
    char *buf = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&buf, &len);
    if (f == NULL) {
        hs_http_error(fd, 500, "out of memory");
        return;
    }
    int rc = hs_live_eval(f, &g_sv.sc, &g_live, &answer);
    fclose(f);
    if (rc != 0) {
        free(buf);
        hs_http_error(fd, 400, answer);
        return;
    }
    answer_memstream(fd, buf, len, "application/json");
}

/* The scenario from the request's pose and positions, run in a child. */
static void api_run(int fd)
{
    const char *answer = NULL;
    if (hs_live_parse(g_req.body, &g_sv.sc, &g_live, &answer) != 0) {
        hs_http_error(fd, 400, answer);
        return;
    }
    hs_live_scenario(&g_sv.sc, &g_live, &g_run_sc);
    char path[PATH_MAX + 16];
    (void)snprintf(path, sizeof path, "%s/from-here.xml", g_sv.tmp);
    FILE *f = fopen(path, "w");
    if (f == NULL || hs_live_write_scenario(f, &g_run_sc) != 0 || fclose(f) != 0) {
        hs_http_error(fd, 500, "cannot write the scenario to run");
        return;
    }
    char run_answer[1024];
    size_t len = 0;
    char *json = run_json(path, &len, run_answer, sizeof run_answer);
    if (json == NULL) {
        hs_http_error(fd, 400, run_answer);
        return;
    }
    hs_http_answer(fd, 200, "application/json", json, len);
    free(json);
}

static void get_page(int fd, int page)
{
    char answer[1024];
    size_t len = 0;
    char *json = run_json(g_sv.scenario_path, &len, answer, sizeof answer);
    if (json == NULL) {
        hs_http_error(fd, 500, answer);
        return;
    }
    if (!page) {
        hs_http_answer(fd, 200, "application/json", json, len);
        free(json);
        return;
    }
    char *buf = NULL;
    size_t n = 0;
    FILE *f = open_memstream(&buf, &n);
    if (f == NULL) {
        free(json);
        hs_http_error(fd, 500, "out of memory");
        return;
    }
    (void)hs_wb_page_head(f);
    (void)fwrite(json, 1, len, f);
    (void)hs_wb_page_tail(f);
    fclose(f);
    free(json);
    answer_memstream(fd, buf, n, "text/html; charset=utf-8");
}

/* Rebuild robutt-sim (`make host KB=DIR`) and, if that worked, restart in place. */
static int api_rebuild(int fd)
{
    kb_poll();
    if (g_sv.kb_errors[0]) {
        hs_http_error(fd, 409, "the knowledge base has errors: the last good one keeps running");
        return 0;
    }
    char log[PATH_MAX + 16], kbarg[PATH_MAX + 8];
    (void)snprintf(log, sizeof log, "%s/make.log", g_sv.tmp);
    (void)snprintf(kbarg, sizeof kbarg, "KB=%s", g_sv.kb_dir);
    const char *mk = getenv("ROBUTT_MAKE");
    char *argv[] = { (char *)(mk != NULL ? mk : "make"), "--no-print-directory", "host", kbarg, NULL };
    int rc = spawn_wait(argv, log);
    if (rc != 0) {
        size_t n = 0;
        char *text = slurp(log, &n);
        const char *tail = text != NULL && n > 900 ? text + n - 900 : text;
        char answer[1024];
        (void)snprintf(answer, sizeof answer, "make host failed: %s", tail != NULL ? tail : "");
        free(text);
        hs_http_error(fd, 500, answer);
        return 0;
    }
    static const char ok[] = "{\"ok\":true,\"message\":\"rebuilt; the server restarts with the new knowledge base\"}";
    hs_http_answer(fd, 200, "application/json", ok, sizeof ok - 1);
    return 1;
}

static int handle(int fd)
{
    int st = hs_http_read(fd, &g_req);
    if (st != 0) {
        hs_http_error(fd, st, st == 413 ? "the body is larger than 65536 bytes"
                              : st == 431 ? "the request head is larger than 8192 bytes"
                              : st == 408 ? "the request did not arrive in time"
                                          : "not an HTTP request");
        return 0;
    }
    /* Only this page may drive the server: another site open in the same
     * browser (its Origin) or a name that resolves here (DNS rebinding, its
     * Host) is refused. Tools that send neither are let in. */
    char value[160], want[2][64];
    (void)snprintf(want[0], sizeof want[0], "127.0.0.1:%u", g_sv.port);
    (void)snprintf(want[1], sizeof want[1], "localhost:%u", g_sv.port);
    if (hs_http_header(&g_req, "Host", value, sizeof value) && strcmp(value, want[0]) != 0 &&
        strcmp(value, want[1]) != 0) {
        hs_http_error(fd, 403, "Host must be 127.0.0.1:PORT");
        return 0;
    }
    if (hs_http_header(&g_req, "Origin", value, sizeof value) &&
        (strncmp(value, "http://", 7) != 0 || (strcmp(value + 7, want[0]) != 0 && strcmp(value + 7, want[1]) != 0))) {
        hs_http_error(fd, 403, "requests from other pages are refused");
        return 0;
    }
    int get = strcmp(g_req.method, "GET") == 0, post = strcmp(g_req.method, "POST") == 0;
    const char *p = g_req.path;
    if (get && (strcmp(p, "/") == 0 || strcmp(p, "/index.html") == 0))
        get_page(fd, 1);
    else if (get && strcmp(p, "/api/scenario") == 0)
        get_page(fd, 0);
    else if (get && strcmp(p, "/api/kb") == 0)
        api_kb(fd);
    else if (post && strcmp(p, "/api/eval") == 0)
        api_eval(fd);
    else if (post && strcmp(p, "/api/run") == 0)
        api_run(fd);
    else if (post && strcmp(p, "/api/rebuild") == 0)
        return api_rebuild(fd);
    else if (strcmp(p, "/") == 0 || strncmp(p, "/api/", 5) == 0)
        hs_http_error(fd, 405, "method not allowed here");
    else
        hs_http_error(fd, 404, "no such page");
    return 0;
}

static volatile sig_atomic_t g_stop;
static void on_signal(int sig)
{
    (void)sig;
    g_stop = 1;
}

static void cleanup(void)
{
    static const char *const names[] = { "run.html", "run.log", "check.log", "make.log", "from-here.xml" };
    for (unsigned i = 0; i < sizeof names / sizeof names[0]; i++) {
        char path[PATH_MAX + 16];
        (void)snprintf(path, sizeof path, "%s/%s", g_sv.tmp, names[i]);
        (void)remove(path);
    }
    (void)rmdir(g_sv.tmp);
}

/* The base's folder unless --kb names another: the one robutt-sim was
 * built from (mk/50-host.mk passes it), else knowledge/<the base's name> */
#ifndef HS_KB_DIR
#define HS_KB_DIR "knowledge/" RB_KB_NAME
#endif

int hs_wb_serve(int argc, char **argv)
{
    serve_t *s = &g_sv;
    memset(s, 0, sizeof *s);
    s->port = SERVE_DEFAULT_PORT;
    s->kb_dir = HS_KB_DIR;
    s->argv = argv - 1;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        const char *v = i + 1 < argc ? argv[i + 1] : NULL;
        if ((strcmp(a, "--port") == 0 || strcmp(a, "--kb") == 0) && v == NULL) {
            hs_diag_error("robutt-sim", 0, "%s needs a value", a);
            return 1;
        }
        if (strcmp(a, "--port") == 0) {
            char *end = NULL;
            unsigned long p = strtoul(v, &end, 10);
            if (v[0] == '\0' || v[0] == '-' || *end != '\0' || p < 1024u || p > 65535u) {
                hs_diag_error("robutt-sim", 0, "%s: '%s' is not a whole number in [%u, %u]", a, v, 1024u, 65535u);
                return 1;
            }
            s->port = (unsigned)p;
            i++;
        } else if (strcmp(a, "--kb") == 0) {
            s->kb_dir = v;
            i++;
        } else if (a[0] == '-' && a[1] == '-') {
            hs_diag_error("robutt-sim", 0, "unknown option '%s' for '%s'", a, "serve");
            return 1;
        } else if (s->scenario_path == NULL) {
            s->scenario_path = a;
        } else {
            hs_diag_error("robutt-sim", 0, "serve takes one scenario file");
            return 1;
        }
    }
    if (s->scenario_path == NULL) {
        hs_diag_error("robutt-sim", 0, "serve takes one scenario file");
        return 1;
    }
    if (hs_scenario_load(s->scenario_path, &hs_kb_classes, hs_kb_robot()->envelope.classes, &s->sc) != RB_OK)
        return 2;
    ssize_t n = readlink("/proc/self/exe", s->exe, sizeof s->exe - 1);
    if (n > 0)
        s->exe[n] = '\0';
    else
        (void)snprintf(s->exe, sizeof s->exe, "%s", s->argv[0]); /* no /proc: as it was called */
    const char *tmpdir = getenv("TMPDIR");
    if (tmpdir == NULL || tmpdir[0] == '\0')
        tmpdir = "/tmp";
    if ((size_t)snprintf(s->tmp, sizeof s->tmp, "%s/robutt-serve-XXXXXX", tmpdir) >= sizeof s->tmp ||
        mkdtemp(s->tmp) == NULL) {
        hs_diag_error("robutt-sim", 0, "serve: cannot create a temporary folder in %s: %s", tmpdir,
                      strerror(errno != 0 ? errno : ENAMETOOLONG));
        return 1;
    }
    s->lfd = hs_http_listen(s->port);
    if (s->lfd < 0) {
        cleanup();
        return 1;
    }
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    (void)sigaction(SIGINT, &sa, NULL);
    (void)sigaction(SIGTERM, &sa, NULL);
    signal(SIGPIPE, SIG_IGN);
    s->kb_sig0 = kb_signature(s->kb_dir);
    s->kb_sig = s->kb_sig0;
    printf("robutt-sim serve: http://127.0.0.1:%u/ (scenario %s, kb %s %.16s)\n", s->port, s->scenario_path,
           s->kb_dir, hs_kb_fingerprint());
    fflush(stdout);
    int restart = 0;
    while (!g_stop && !restart) {
        int fd = hs_http_accept(s->lfd, KB_POLL_MS);
        if (fd < 0) {
            kb_poll();
            continue;
        }
        restart = handle(fd);
    }
    close(s->lfd);
    cleanup();
    if (restart) {
        execv(s->exe, s->argv);
        hs_diag_error("robutt-sim", 0, "serve: cannot restart: %s", strerror(errno));
        return 1;
    }
    return 0;
}
