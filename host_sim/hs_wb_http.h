/*
 * hs_wb_http.h - the smallest HTTP/1.0 server live mode needs: a listening
 * socket on 127.0.0.1 only, one request read with hard bounds, one answer,
 * the connection closed. Host only (POSIX sockets).
 */
#ifndef HS_WB_HTTP_H
#define HS_WB_HTTP_H

#include <stddef.h>

#define HS_HTTP_MAX_HEAD 8192u
#define HS_HTTP_MAX_BODY 65536u
#define HS_HTTP_TIMEOUT_MS 2000

typedef struct {
    char method[8];
    char path[256];
    char head[HS_HTTP_MAX_HEAD + 1];
    char body[HS_HTTP_MAX_BODY + 1]; /* NUL-terminated */
    size_t body_len;
} hs_http_req_t;

/* Listen on 127.0.0.1:port. The socket, or -1 with the message printed. */
int hs_http_listen(unsigned port);

/* Wait up to timeout_ms for a connection: its socket, or -1 if none. */
int hs_http_accept(int lfd, int timeout_ms);

/* Read one request. 0, or the HTTP status to answer with (400, 408, 413,
 * 431) when it is not a request this server takes. */
int hs_http_read(int fd, hs_http_req_t *req);

/* The value of header `name` (case-insensitive) into out, trimmed. 1 if
 * present, 0 if not (out is then ""). */
int hs_http_header(const hs_http_req_t *req, const char *name, char *out, size_t size);

/* Answer and close fd. */
void hs_http_answer(int fd, int status, const char *type, const void *body, size_t len);

/* {"error": answer} with the status. */
void hs_http_error(int fd, int status, const char *answer);

#endif /* HS_WB_HTTP_H */
