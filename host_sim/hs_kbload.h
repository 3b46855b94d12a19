/*
 * hs_kbload.h - robutt-sim's --kb FILE.rbk|KB_DIR: a knowledge image read
 * from a file, or a knowledge base folder packed on the fly by robutt-gen
 * (`robutt-gen pack`, docs/knowledge-image.md), then bound (hs_kb_use).
 *
 * The generator is $ROBUTT_GEN when set, else the .venv of the checkout
 * robutt-sim was built in (../../.venv/bin/robutt-gen from the executable,
 * build/host/robutt-sim), else robutt-gen on the PATH.
 */
#ifndef HS_KBLOAD_H
#define HS_KBLOAD_H

/* Largest image read (bytes). */
#define HS_KB_MAX_IMAGE (1u << 20)

/* 0, or -1 with every `path: error: ...` printed (the generator's own
 * messages first, for a folder that does not compile). */
int hs_kbload(const char *path);

#endif /* HS_KBLOAD_H */
