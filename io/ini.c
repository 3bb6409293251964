/* The INI lexer shared by scene, knob and board files; see vl_ini.h. */
#include <stdio.h>
#include <string.h>
#include "vl_error.h"
#include "vl_ini.h"

/* How much of an offending line an error message echoes. */
#define ECHO "%.64s"

int vl_ini_vfail(vl_err *err, int code, const vl_ini_where *w, const char *fmt, va_list ap)
{
    char loc[320], detail[320];
    const char *name = w->name ? w->name : "<text>";

    if (w->line)
        snprintf(loc, sizeof loc, "%.200s:%u: ", name, w->line);
    else
        snprintf(loc, sizeof loc, "%.200s: ", name);
    vsnprintf(detail, sizeof detail, fmt, ap);
    if (w->section && w->key)
        return vl_fail(err, code, "%s[%.64s] %.128s: %s", loc, w->section, w->key, detail);
    if (w->section)
        return vl_fail(err, code, "%s[%.64s] %s", loc, w->section, detail);
    if (w->key)
        return vl_fail(err, code, "%s%.128s: %s", loc, w->key, detail);
    return vl_fail(err, code, "%s%s", loc, detail);
}

int vl_ini_fail(vl_err *err, int code, const vl_ini_where *w, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    int rc = vl_ini_vfail(err, code, w, fmt, ap);
    va_end(ap);
    return rc;
}

int vl_ini_is_space(char c)
{
    return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f';
}

char *vl_ini_trim(char *s)
{
    while (vl_ini_is_space(*s))
        s++;
    size_t n = strlen(s);
    while (n > 0 && vl_ini_is_space(s[n - 1]))
        s[--n] = '\0';
    return s;
}

void vl_ini_init(vl_ini_lexer *lx, const char *text, size_t len, const char *name)
{
    static const char bom[3] = {(char)0xEF, (char)0xBB, (char)0xBF};
    memset(lx, 0, sizeof *lx);
    lx->text = text;
    lx->len = text ? len : 0;
    lx->name = name;
    if (lx->len >= 3 && memcmp(text, bom, 3) == 0)
        lx->pos = 3;
}

vl_ini_where vl_ini_where_of(const vl_ini_lexer *lx, const vl_ini_item *it)
{
    vl_ini_where w = {lx->name, it ? it->line : lx->line, it ? it->section : NULL, NULL};
    return w;
}

/* '#' starts a comment at the start of a line or after whitespace, so "a#b.raw" is a path. */
static void strip_comment(char *line)
{
    for (size_t i = 0; line[i]; i++)
        if (line[i] == '#' && (i == 0 || vl_ini_is_space(line[i - 1]))) {
            line[i] = '\0';
            return;
        }
}

static int lex_header(vl_ini_lexer *lx, char *line, vl_ini_item *it, vl_err *err)
{
    vl_ini_where w = {lx->name, lx->line, NULL, NULL};
    size_t n = strlen(line);
    lx->has_section = 0;
    if (n < 2 || line[n - 1] != ']')
        return vl_ini_fail(err, VL_ERR_FORMAT, &w, "malformed section header '" ECHO "'", line);
    line[n - 1] = '\0';
    char *name = vl_ini_trim(line + 1);
    if (strlen(name) >= sizeof lx->section)
        return vl_ini_fail(err, VL_ERR_FORMAT, &w, "unknown section [" ECHO "]", name);
    memcpy(lx->section, name, strlen(name) + 1);
    lx->has_section = 1;
    it->kind = VL_INI_SECTION;
    it->section = lx->section;
    return 1;
}

static int lex_line(vl_ini_lexer *lx, char *line, vl_ini_item *it, vl_err *err)
{
    vl_ini_where w = {lx->name, lx->line, lx->has_section ? lx->section : NULL, NULL};
    strip_comment(line);
    line = vl_ini_trim(line);
    if (!*line)
        return 0;
    if (*line == '[')
        return lex_header(lx, line, it, err);
    char *eq = strchr(line, '=');
    if (!eq) {
        w.section = NULL;
        return vl_ini_fail(err, VL_ERR_FORMAT, &w, "expected 'key = value', got '" ECHO "'", line);
    }
    *eq = '\0';
    it->key = vl_ini_trim(line);
    it->value = vl_ini_trim(eq + 1);
    if (!*it->key)
        return vl_ini_fail(err, VL_ERR_FORMAT, &w, "missing key before '='");
    it->kind = VL_INI_KEY;
    it->section = w.section;
    return 1;
}

int vl_ini_next(vl_ini_lexer *lx, vl_ini_item *it, vl_err *err)
{
    memset(it, 0, sizeof *it);
    while (lx->pos < lx->len) {
        const char *start = lx->text + lx->pos;
        const char *nl = memchr(start, '\n', lx->len - lx->pos);
        size_t n = nl ? (size_t)(nl - start) : lx->len - lx->pos;
        vl_ini_where w = {lx->name, ++lx->line, NULL, NULL};
        lx->pos += n + (nl ? 1 : 0);
        if (n >= sizeof lx->buf)
            return vl_ini_fail(err, VL_ERR_RANGE, &w, "line longer than %d bytes",
                               VL_INI_LINE_MAX - 1);
        if (memchr(start, '\0', n))
            return vl_ini_fail(err, VL_ERR_FORMAT, &w, "NUL byte in line");
        memcpy(lx->buf, start, n);
        lx->buf[n] = '\0';
        it->line = lx->line;
        int rc = lex_line(lx, lx->buf, it, err);
        if (rc)
            return rc;
    }
    return 0;
}

int vl_ini_split_override(char *buf, char **section, char **key, char **value, vl_err *err)
{
    vl_ini_where w = {"--set", 0, NULL, NULL};
    char *eq = strchr(buf, '=');
    char *dot = eq ? memchr(buf, '.', (size_t)(eq - buf)) : NULL;
    if (!eq || !dot)
        return vl_ini_fail(err, VL_ERR_FORMAT, &w, "expected 'section.key=value', got '" ECHO "'",
                           buf);
    *eq = '\0';
    *dot = '\0';
    *section = vl_ini_trim(buf);
    *key = vl_ini_trim(dot + 1);
    *value = vl_ini_trim(eq + 1);
    return 0;
}
