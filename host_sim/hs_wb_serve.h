/*
 * hs_wb_serve.h - live mode of the workbench (docs/workbench.md):
 *
 *   robutt-sim serve SCENARIO.xml [--port N] [--kb DIR]
 *
 * An HTTP/1.0 server on 127.0.0.1 only (POSIX sockets, one request at a
 * time, every request bounded: 8 KiB of headers, 64 KiB of body, 2 s to
 * arrive). It serves the workbench page of the scenario and answers the
 * page's requests: one engine step for a snapshot of moved objects (the
 * same C code as replay, a fresh engine), a whole run from a pose (this
 * same binary's `run`, on a scenario written for it), the knowledge base's
 * state on disk (`robutt-gen check` on every change) and a rebuild. A bad
 * request gets an error status and {"error": "..."}; the server goes on.
 */
#ifndef HS_WB_SERVE_H
#define HS_WB_SERVE_H

/* argv[0] is "serve". Returns an exit code (1: usage or the socket). */
int hs_wb_serve(int argc, char **argv);

#endif /* HS_WB_SERVE_H */
