/* The one INI lexer behind scene, knob and board files (io/ini.c): lines, [sections],
 * key = value, '#' comments, line numbers, and the "NAME:LINE: [section] key: " prefix of
 * every error those files give. Meaning is the readers' business, through their key tables. */
#ifndef VL_INI_H
#define VL_INI_H

#include <stdarg.h>
#include <stddef.h>
#include "vl_io.h"

/* A line longer than this is an error rather than silently cut. */
#define VL_INI_LINE_MAX 4096
#define VL_INI_SECTION_MAX 64

/* Where a value came from, for the prefix of errors. */
typedef struct {
    const char *name;    /* the file's name, or "--set" */
    unsigned line;       /* 0: no line (an override, a check over the whole file) */
    const char *section; /* NULL: none, or none worth naming */
    const char *key;     /* NULL before the key is known */
} vl_ini_where;

/* "NAME:LINE: [section] key: MESSAGE" (parts left out when unknown), escaped as vl_fail
 * does, in err; returns code. */
int vl_ini_fail(vl_err *err, int code, const vl_ini_where *w, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));
int vl_ini_vfail(vl_err *err, int code, const vl_ini_where *w, const char *fmt, va_list ap);

typedef enum { VL_INI_SECTION, VL_INI_KEY } vl_ini_kind;

/* One item of a file. The strings point into the lexer and live until the next call. */
typedef struct {
    vl_ini_kind kind;
    unsigned line;
    const char *section; /* the header's name, or the section a key is in (NULL before any) */
    char *key, *value;   /* VL_INI_KEY only: trimmed; value may be "" */
} vl_ini_item;

typedef struct {
    const char *text, *name;
    size_t len, pos;
    unsigned line;
    int has_section;
    char section[VL_INI_SECTION_MAX];
    char buf[VL_INI_LINE_MAX];
} vl_ini_lexer;

/* A UTF-8 byte order mark at the start is passed over. */
void vl_ini_init(vl_ini_lexer *lx, const char *text, size_t len, const char *name);
/* 1: the next item in *it; 0: the end; negative: a malformed line, the message in err. */
int vl_ini_next(vl_ini_lexer *lx, vl_ini_item *it, vl_err *err);
/* The lexer's position as a vl_ini_where for the item it returned last. */
vl_ini_where vl_ini_where_of(const vl_ini_lexer *lx, const vl_ini_item *it);

/* "section.key=value" cut in place (buf is modified, each part trimmed); the key is
 * everything between the first '.' and the first '=' (knob keys hold dots). 0, or
 * negative with err naming the problem under the name "--set". */
int vl_ini_split_override(char *buf, char **section, char **key, char **value, vl_err *err);

/* A reader for one section a file's main reader does not know: each key of it in turn,
 * with the where its errors take. */
typedef struct {
    const char *section;
    int (*key)(void *ctx, const vl_ini_item *it, const vl_ini_where *w, vl_err *err);
    void *ctx;
} vl_ini_section_reader;

/* vl_scene_parse, handing the keys of other->section (the [knobs] of a scene file) to
 * other from the same pass; with other NULL, [knobs] is passed over (io/scene_file.c). */
int vl_scene_parse_with(const char *text, size_t len, const char *name, vl_scene *out,
                        const vl_ini_section_reader *other, vl_err *err);

/* ASCII white space, independent of the C locale. */
int vl_ini_is_space(char c);
char *vl_ini_trim(char *s);

#endif
