/* hs_wb_http.c - see hs_wb_http.h. */
#define _POSIX_C_SOURCE 200809L
#include "hs_wb_http.h"

#include <arpa/inet.h>
#include <errno.h>
#include <netinet/in.h>
#include <poll.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include "hs_diag.h"

int hs_http_listen(unsigned port)
{
    int fd = socket(AF_INET, SOCK_STREAM, 0);
    if (fd < 0) {
        hs_diag_error("robutt-sim", 0, "serve: cannot listen on 127.0.0.1:%u: %s", port, strerror(errno));
        return -1;
    }
    int one = 1;
    (void)setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    struct sockaddr_in a;
    memset(&a, 0, sizeof a);
    a.sin_family = AF_INET;
    a.sin_port = htons((uint16_t)port);
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK); /* 127.0.0.1 only, never another address */
    if (bind(fd, (struct sockaddr *)&a, sizeof a) != 0 || listen(fd, 8) != 0) {
        hs_diag_error("robutt-sim", 0, "serve: cannot listen on 127.0.0.1:%u: %s", port, strerror(errno));
        close(fd);
        return -1;
    }
    return fd;
}

int hs_http_accept(int lfd, int timeout_ms)
{
    struct pollfd p = { lfd, POLLIN, 0 };
    if (poll(&p, 1, timeout_ms) <= 0)
        return -1;
    return accept(lfd, NULL, NULL);
}

static double now_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec * 1e3 + (double)ts.tv_nsec / 1e6;
}

/* Read into buf[have..cap) until want bytes or the deadline. -1 on timeout or close. */
static int read_some(int fd, char *buf, size_t cap, size_t *have, double deadline)
{
    double left = deadline - now_ms();
    if (left <= 0.0)
        return -1;
    struct pollfd p = { fd, POLLIN, 0 };
    if (poll(&p, 1, (int)left + 1) <= 0)
        return -1;
    ssize_t n = recv(fd, buf + *have, cap - *have, 0);
    if (n <= 0)
        return -1;
    *have += (size_t)n;
    return 0;
}

int hs_http_read(int fd, hs_http_req_t *req)
{
    double deadline = now_ms() + HS_HTTP_TIMEOUT_MS;
    size_t have = 0;
    char *end = NULL;
    req->head[0] = '\0';
    while (end == NULL) {
        if (have >= HS_HTTP_MAX_HEAD)
            return 431;
        if (read_some(fd, req->head, HS_HTTP_MAX_HEAD, &have, deadline) != 0)
            return have ? 408 : 400;
        req->head[have] = '\0';
        if (memchr(req->head, '\0', have) != NULL)
            return 400;
        end = strstr(req->head, "\r\n\r\n");
    }
    size_t head_len = (size_t)(end - req->head) + 4u;
    /* request line: METHOD SP PATH SP HTTP/1.x */
    char version[16];
    if (sscanf(req->head, "%7s %255s %15s", req->method, req->path, version) != 3 ||
        strncmp(version, "HTTP/1.", 7) != 0 || req->path[0] != '/')
        return 400;
    size_t clen = 0;
    for (char *line = strstr(req->head, "\r\n"); line != NULL && line < end; line = strstr(line + 2, "\r\n")) {
        if (strncasecmp(line + 2, "Content-Length:", 15) == 0) {
            char *e = NULL;
            const char *v = line + 17;
            while (*v == ' ')
                v++;
            unsigned long n = strtoul(v, &e, 10);
            if (e == v || (*e != '\r' && *e != ' '))
                return 400;
            if (n > HS_HTTP_MAX_BODY)
                return 413;
            clen = (size_t)n;
        }
    }
    size_t extra = have - head_len;
    if (extra > clen)
        return 400;
    memcpy(req->body, req->head + head_len, extra);
    req->body_len = extra;
    while (req->body_len < clen)
        if (read_some(fd, req->body, clen, &req->body_len, deadline) != 0)
            return 408;
    req->body[req->body_len] = '\0';
    return 0;
}

int hs_http_header(const hs_http_req_t *req, const char *name, char *out, size_t size)
{
    size_t n = strlen(name);
    out[0] = '\0';
    const char *end = strstr(req->head, "\r\n\r\n");
    for (const char *line = strstr(req->head, "\r\n"); line != NULL && line < end; line = strstr(line + 2, "\r\n")) {
        const char *h = line + 2;
        if (strncasecmp(h, name, n) != 0 || h[n] != ':')
            continue;
        const char *v = h + n + 1;
        while (*v == ' ' || *v == '\t')
            v++;
        size_t k = 0;
        while (v[k] != '\r' && v[k] != '\0' && k + 1 < size) {
            out[k] = v[k];
            k++;
        }
        while (k > 0 && (out[k - 1] == ' ' || out[k - 1] == '\t'))
            k--;
        out[k] = '\0';
        return 1;
    }
    return 0;
}

static const char *reason(int status)
{
    switch (status) {
    case 200: return "OK";
    case 400: return "Bad Request";
    case 404: return "Not Found";
    case 405: return "Method Not Allowed";
    case 408: return "Request Timeout";
    case 413: return "Payload Too Large";
    case 431: return "Request Header Fields Too Large";
    case 409: return "Conflict";
    case 403: return "Forbidden";
    default: return "Internal Server Error";
    }
}

static void send_all(int fd, const void *buf, size_t len)
{
    const char *p = buf;
    while (len > 0) {
        ssize_t n = send(fd, p, len, MSG_NOSIGNAL);
        if (n <= 0)
            return; /* the client went away: nothing more to do */
        p += n;
        len -= (size_t)n;
    }
}

void hs_http_answer(int fd, int status, const char *type, const void *body, size_t len)
{
    char head[256];
    int n = snprintf(head, sizeof head,
                     "HTTP/1.0 %d %s\r\nContent-Type: %s\r\nContent-Length: %zu\r\nCache-Control: no-store\r\n"
                     "Connection: close\r\n\r\n",
                     status, reason(status), type, len);
    send_all(fd, head, (size_t)n);
    send_all(fd, body, len);
    shutdown(fd, SHUT_WR);
    close(fd);
}

void hs_http_error(int fd, int status, const char *answer)
{
    char buf[1024];
    size_t k = 0;
    k += (size_t)snprintf(buf, sizeof buf, "{\"error\":\"");
    for (const char *s = answer; *s && k + 8 < sizeof buf; s++) {
        unsigned char c = (unsigned char)*s;
        if (c == '"' || c == '\\')
            k += (size_t)snprintf(buf + k, sizeof buf - k, "\\%c", c);
        else if (c < 0x20u)
            k += (size_t)snprintf(buf + k, sizeof buf - k, "\\u%04x", c);
        else
            buf[k++] = (char)c;
    }
    k += (size_t)snprintf(buf + k, sizeof buf - k, "\"}");
    hs_http_answer(fd, status, "application/json", buf, k);
}
