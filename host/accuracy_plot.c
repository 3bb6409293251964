/* The accuracy plot: one layout, written as SVG text or rasterised into an RGB image. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include "accuracy_plot.h"
#include "vl_error.h"

#define W VL_ACC_PLOT_WIDTH
#define H VL_ACC_PLOT_HEIGHT
#define MAX_TICKS 48

static const uint32_t palette[VL_ACC_PLOT_MAX_GROUPS] = {0x000000, 0x1f77b4, 0xff7f0e, 0x2ca02c,
                                                         0x9467bd, 0x8c564b, 0xe377c2, 0x7f7f7f};
#define FRONT_RGB 0xd62728u
#define GRID_RGB 0xe4e4e4u
#define TEXT_RGB 0x222222u

typedef struct {
    double x0, x1, y0, y1;           /* axis ranges, log10 */
    double left, right, top, bottom; /* plot area, pixels */
    double err_floor;                /* errors of 0 are drawn here (on a log axis) */
    double xt[MAX_TICKS], yt[MAX_TICKS];
    int nxt, nyt;
} layout;

static int drawable(const vl_acc_point *p)
{
    return isfinite(p->time_ms) && p->time_ms > 0 && isfinite(p->rmse) && p->rmse >= 0;
}

/* A log range around [lo, hi] (positive), at least 0.7 decades, padded 6 % each side. */
static void log_range(double lo, double hi, double *a, double *b)
{
    double l = log10(lo), h = log10(hi);
    if (h - l < 0.7) {
        double c = 0.5 * (l + h);
        l = c - 0.35;
        h = c + 0.35;
    }
    double pad = 0.06 * (h - l);
    *a = l - pad;
    *b = h + pad;
}

static int log_ticks(double a, double b, double *t)
{
    static const double fine[] = {1, 2, 3, 5}, mid[] = {1, 2, 5}, coarse[] = {1};
    const double *m = b - a < 1.5 ? fine : b - a < 3.5 ? mid : coarse;
    int nm = b - a < 1.5 ? 4 : b - a < 3.5 ? 3 : 1;
    int n = 0;
    for (int k = (int)floor(a); k <= (int)ceil(b) && n < MAX_TICKS; k++)
        for (int i = 0; i < nm && n < MAX_TICKS; i++) {
            double v = m[i] * pow(10, k), lv = log10(v);
            if (lv >= a && lv <= b)
                t[n++] = v;
        }
    return n;
}

static void make_layout(const vl_acc_plot *p, layout *L)
{
    double tlo = INFINITY, thi = 0, elo = INFINITY, ehi = 0;
    int zero = 0;
    for (size_t i = 0; i < p->n; i++) {
        const vl_acc_point *q = &p->pts[i];
        if (!drawable(q))
            continue;
        tlo = fmin(tlo, q->time_ms);
        thi = fmax(thi, q->time_ms);
        if (q->rmse > 0) {
            elo = fmin(elo, q->rmse);
            ehi = fmax(ehi, q->rmse);
        } else {
            zero = 1;
        }
    }
    if (!(thi > 0))
        tlo = thi = 1;
    if (!(ehi > 0))
        elo = ehi = 1e-5;
    L->err_floor = elo;
    if (zero)
        L->err_floor = elo = elo / 2;
    log_range(tlo, thi, &L->x0, &L->x1);
    log_range(elo, ehi, &L->y0, &L->y1);
    L->left = 90;
    L->right = W - 230;
    L->top = 70;
    L->bottom = H - 70;
    L->nxt = log_ticks(L->x0, L->x1, L->xt);
    L->nyt = log_ticks(L->y0, L->y1, L->yt);
}

static double px_x(const layout *L, double t)
{
    return L->left + (log10(t) - L->x0) / (L->x1 - L->x0) * (L->right - L->left);
}

static double px_y(const layout *L, double e)
{
    e = e > L->err_floor ? e : L->err_floor;
    return L->bottom - (log10(e) - L->y0) / (L->y1 - L->y0) * (L->bottom - L->top);
}

/* Front points in order of time, for the connecting line. Returns their count. */
static size_t front_order(const vl_acc_plot *p, size_t *idx)
{
    size_t n = 0;
    for (size_t i = 0; i < p->n; i++)
        if (p->pts[i].on_front && drawable(&p->pts[i])) {
            size_t j = n++;
            while (j > 0 && p->pts[idx[j - 1]].time_ms > p->pts[i].time_ms) {
                idx[j] = idx[j - 1];
                j--;
            }
            idx[j] = i;
        }
    return n;
}

/* Places the labels of the front points (in time order) so that they do not overlap each
 * other: above right, below right, above left or below left of the dot, the first free
 * one. (x, y) is the label's baseline start; char_w the width of one character. */
static void place_labels(const vl_acc_plot *p, const layout *L, const size_t *idx, size_t nf,
                         double char_w, double *lx, double *ly)
{
    static const double dx[] = {8, 8, -8, -8}, dy[] = {-8, 16, -8, 16};
    for (size_t k = 0; k < nf; k++) {
        const vl_acc_point *q = &p->pts[idx[k]];
        double x = px_x(L, q->time_ms), y = px_y(L, q->rmse);
        double w = char_w * (double)strlen(q->label ? q->label : "");
        int best = 0;
        for (int c = 0; c < 4; c++) {
            double x0 = dx[c] > 0 ? x + dx[c] : x + dx[c] - w, y0 = y + dy[c];
            int clash = x0 < 0 || x0 + w > W;
            for (size_t j = 0; j < k && !clash; j++) {
                double wj = char_w *
                            (double)strlen(p->pts[idx[j]].label ? p->pts[idx[j]].label : "");
                clash = x0 < lx[j] + wj && lx[j] < x0 + w && fabs(y0 - ly[j]) < 11;
            }
            if (!clash) {
                best = c;
                break;
            }
        }
        lx[k] = dx[best] > 0 ? x + dx[best] : x + dx[best] - w;
        ly[k] = y + dy[best];
    }
}

static const char *x_title = "median time per frame (ms, log scale)";
static const char *y_title = "RMSE vs double-precision reference (linear RGB 0..1, log scale)";
static const char *front_title = "Pareto front (by RMSE)";

/* ---- SVG ------------------------------------------------------------------------- */

static void xml_text(FILE *f, const char *s)
{
    for (; s && *s; s++) {
        switch (*s) {
        case '&':
            fputs("&amp;", f);
            break;
        case '<':
            fputs("&lt;", f);
            break;
        case '>':
            fputs("&gt;", f);
            break;
        case '"':
            fputs("&quot;", f);
            break;
        default:
            fputc(*s, f);
        }
    }
}

static void svg_axes(FILE *f, const layout *L)
{
    fprintf(f, "<g stroke=\"#%06x\" stroke-width=\"1\">\n", GRID_RGB);
    for (int i = 0; i < L->nxt; i++) {
        double x = px_x(L, L->xt[i]);
        fprintf(f, "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\"/>\n", x, L->top, x,
                L->bottom);
    }
    for (int i = 0; i < L->nyt; i++) {
        double y = px_y(L, L->yt[i]);
        fprintf(f, "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\"/>\n", L->left, y,
                L->right, y);
    }
    fprintf(f,
            "</g>\n<rect x=\"%.1f\" y=\"%.1f\" width=\"%.1f\" height=\"%.1f\" fill=\"none\" "
            "stroke=\"#%06x\"/>\n",
            L->left, L->top, L->right - L->left, L->bottom - L->top, TEXT_RGB);
    fprintf(f, "<g font-size=\"12\" fill=\"#%06x\" stroke=\"#%06x\">\n", TEXT_RGB, TEXT_RGB);
    for (int i = 0; i < L->nxt; i++) {
        double x = px_x(L, L->xt[i]);
        fprintf(f,
                "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\"/>"
                "<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"middle\" stroke=\"none\">%g</text>\n",
                x, L->bottom, x, L->bottom + 5, x, L->bottom + 19, L->xt[i]);
    }
    for (int i = 0; i < L->nyt; i++) {
        double y = px_y(L, L->yt[i]);
        fprintf(f,
                "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\"/>"
                "<text x=\"%.1f\" y=\"%.1f\" text-anchor=\"end\" stroke=\"none\">%g</text>\n",
                L->left - 5, y, L->left, y, L->left - 8, y + 4, L->yt[i]);
    }
    fprintf(f,
            "</g>\n<text x=\"%.1f\" y=\"%d\" font-size=\"14\" text-anchor=\"middle\">%s</text>\n",
            0.5 * (L->left + L->right), H - 28, x_title);
    fprintf(f,
            "<text transform=\"translate(24 %.1f) rotate(-90)\" font-size=\"14\" "
            "text-anchor=\"middle\">%s</text>\n",
            0.5 * (L->top + L->bottom), y_title);
}

static void svg_legend(FILE *f, const vl_acc_plot *p, const layout *L)
{
    double x = L->right + 24, y = L->top + 10;
    fprintf(f, "<g font-size=\"13\">\n");
    for (int g = 0; g < p->n_groups && g < VL_ACC_PLOT_MAX_GROUPS; g++, y += 22) {
        fprintf(f,
                "<rect x=\"%.1f\" y=\"%.1f\" width=\"10\" height=\"10\" fill=\"#%06x\"/>"
                "<text x=\"%.1f\" y=\"%.1f\">",
                x, y - 9, palette[g], x + 18, y);
        xml_text(f, p->group_names[g]);
        fprintf(f, "</text>\n");
    }
    fprintf(f,
            "<path d=\"M %.1f %.1f h 22\" stroke=\"#%06x\" stroke-width=\"2\"/>"
            "<rect x=\"%.1f\" y=\"%.1f\" width=\"10\" height=\"10\" fill=\"white\" "
            "stroke=\"#%06x\" stroke-width=\"2.5\"/><text x=\"%.1f\" y=\"%.1f\">%s</text>\n",
            x - 6, y - 4, FRONT_RGB, x, y - 9, FRONT_RGB, x + 24, y, front_title);
    y += 22;
    fprintf(f,
            "<text x=\"%.1f\" y=\"%.1f\" font-size=\"11\" fill=\"#555\">no other setting is "
            "at least as</text>\n<text x=\"%.1f\" y=\"%.1f\" font-size=\"11\" fill=\"#555\">fast "
            "and as accurate,</text>\n<text x=\"%.1f\" y=\"%.1f\" font-size=\"11\" "
            "fill=\"#555\">and better in one</text>\n</g>\n",
            x, y, x, y + 14, x, y + 28);
}

int vl_acc_plot_svg(FILE *f, const vl_acc_plot *p)
{
    layout L;
    make_layout(p, &L);
    fprintf(f,
            "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%d\" height=\"%d\" "
            "viewBox=\"0 0 %d %d\" font-family=\"sans-serif\">\n",
            W, H, W, H);
    fprintf(f, "<rect width=\"%d\" height=\"%d\" fill=\"white\"/>\n", W, H);
    fprintf(f,
            "<text x=\"%d\" y=\"30\" font-size=\"18\" font-weight=\"bold\" text-anchor=\"middle\">",
            W / 2);
    xml_text(f, p->title);
    fprintf(f, "</text>\n");
    if (p->subtitle) {
        fprintf(f, "<text x=\"%d\" y=\"52\" font-size=\"12\" fill=\"#555\" text-anchor=\"middle\">",
                W / 2);
        xml_text(f, p->subtitle);
        fprintf(f, "</text>\n");
    }
    svg_axes(f, &L);

    size_t *idx = malloc((p->n + 1) * sizeof *idx);
    if (!idx)
        return -1;
    size_t nf = front_order(p, idx);
    fprintf(f, "<polyline fill=\"none\" stroke=\"#%06x\" stroke-width=\"2\" points=\"", FRONT_RGB);
    for (size_t k = 0; k < nf; k++)
        fprintf(f, "%s%.1f,%.1f", k ? " " : "", px_x(&L, p->pts[idx[k]].time_ms),
                px_y(&L, p->pts[idx[k]].rmse));
    fprintf(f, "\"/>\n");
    for (int pass = 0; pass < 2; pass++) /* front points last, on top */
        for (size_t i = 0; i < p->n; i++) {
            const vl_acc_point *q = &p->pts[i];
            if (!drawable(q) || !!q->on_front != pass)
                continue;
            uint32_t fill = palette[(unsigned)q->group % VL_ACC_PLOT_MAX_GROUPS];
            fprintf(f,
                    "<circle cx=\"%.1f\" cy=\"%.1f\" r=\"%s\" fill=\"#%06x\" stroke=\"#%06x\" "
                    "stroke-width=\"%s\"><title>",
                    px_x(&L, q->time_ms), px_y(&L, q->rmse), pass ? "6" : "4.5", fill,
                    pass ? FRONT_RGB : 0xffffffu, pass ? "2.5" : "1");
            xml_text(f, q->label);
            fprintf(f, ": %.3g ms, RMSE %.3g</title></circle>\n", q->time_ms, q->rmse);
        }
    double *lx = malloc((nf + 1) * 2 * sizeof *lx);
    if (!lx) {
        free(idx);
        return -1;
    }
    place_labels(p, &L, idx, nf, 6, lx, lx + nf);
    fprintf(f, "<g font-size=\"10\" fill=\"#%06x\">\n", TEXT_RGB);
    for (size_t k = 0; k < nf; k++) {
        fprintf(f, "<text x=\"%.1f\" y=\"%.1f\">", lx[k], lx[nf + k]);
        xml_text(f, p->pts[idx[k]].label);
        fprintf(f, "</text>\n");
    }
    fprintf(f, "</g>\n");
    free(lx);
    free(idx);
    svg_legend(f, p, &L);
    fprintf(f, "</svg>\n");
    return ferror(f) ? -1 : 0;
}

/* ---- PNG: a small rasteriser with a 5x7 bitmap font (upper case) ------------------- */

typedef struct {
    uint8_t *px; /* W*H*3 */
} canvas;

static void put(canvas *c, int x, int y, uint32_t rgb)
{
    if (x < 0 || y < 0 || x >= W || y >= H)
        return;
    uint8_t *d = c->px + ((size_t)y * W + (size_t)x) * 3;
    d[0] = (uint8_t)(rgb >> 16);
    d[1] = (uint8_t)(rgb >> 8);
    d[2] = (uint8_t)rgb;
}

static void fill_rect(canvas *c, int x0, int y0, int x1, int y1, uint32_t rgb)
{
    for (int y = y0; y <= y1; y++)
        for (int x = x0; x <= x1; x++)
            put(c, x, y, rgb);
}

static void disc(canvas *c, double cx, double cy, double r, uint32_t rgb)
{
    for (int y = (int)floor(cy - r); y <= (int)ceil(cy + r); y++)
        for (int x = (int)floor(cx - r); x <= (int)ceil(cx + r); x++)
            if ((x - cx) * (x - cx) + (y - cy) * (y - cy) <= r * r)
                put(c, x, y, rgb);
}

/* A line of width about 2*half+1, stamped along its length. */
static void line(canvas *c, double x0, double y0, double x1, double y1, int half, uint32_t rgb)
{
    double len = hypot(x1 - x0, y1 - y0);
    int n = (int)ceil(len) + 1;
    for (int i = 0; i <= n; i++) {
        double t = (double)i / n;
        int x = (int)lround(x0 + t * (x1 - x0)), y = (int)lround(y0 + t * (y1 - y0));
        fill_rect(c, x - half, y - half, x + half, y + half, rgb);
    }
}

static const char font_chars[] = "0123456789ABCDEFGHIJKLMNOPQRSTUVWXYZ.,-+=()/:_*><%?';";
static const uint8_t font[][7] = {
    {0x0E, 0x11, 0x13, 0x15, 0x19, 0x11, 0x0E}, {0x04, 0x0C, 0x04, 0x04, 0x04, 0x04, 0x0E},
    {0x0E, 0x11, 0x01, 0x02, 0x04, 0x08, 0x1F}, {0x1F, 0x02, 0x04, 0x02, 0x01, 0x11, 0x0E},
    {0x02, 0x06, 0x0A, 0x12, 0x1F, 0x02, 0x02}, {0x1F, 0x10, 0x1E, 0x01, 0x01, 0x11, 0x0E},
    {0x06, 0x08, 0x10, 0x1E, 0x11, 0x11, 0x0E}, {0x1F, 0x01, 0x02, 0x04, 0x08, 0x08, 0x08},
    {0x0E, 0x11, 0x11, 0x0E, 0x11, 0x11, 0x0E}, {0x0E, 0x11, 0x11, 0x0F, 0x01, 0x02, 0x0C},
    {0x0E, 0x11, 0x11, 0x11, 0x1F, 0x11, 0x11}, {0x1E, 0x11, 0x11, 0x1E, 0x11, 0x11, 0x1E},
    {0x0E, 0x11, 0x10, 0x10, 0x10, 0x11, 0x0E}, {0x1C, 0x12, 0x11, 0x11, 0x11, 0x12, 0x1C},
    {0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x1F}, {0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x10},
    {0x0E, 0x11, 0x10, 0x17, 0x11, 0x11, 0x0F}, {0x11, 0x11, 0x11, 0x1F, 0x11, 0x11, 0x11},
    {0x0E, 0x04, 0x04, 0x04, 0x04, 0x04, 0x0E}, {0x07, 0x02, 0x02, 0x02, 0x02, 0x12, 0x0C},
    {0x11, 0x12, 0x14, 0x18, 0x14, 0x12, 0x11}, {0x10, 0x10, 0x10, 0x10, 0x10, 0x10, 0x1F},
    {0x11, 0x1B, 0x15, 0x15, 0x11, 0x11, 0x11}, {0x11, 0x11, 0x19, 0x15, 0x13, 0x11, 0x11},
    {0x0E, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E}, {0x1E, 0x11, 0x11, 0x1E, 0x10, 0x10, 0x10},
    {0x0E, 0x11, 0x11, 0x11, 0x15, 0x12, 0x0D}, {0x1E, 0x11, 0x11, 0x1E, 0x14, 0x12, 0x11},
    {0x0F, 0x10, 0x10, 0x0E, 0x01, 0x01, 0x1E}, {0x1F, 0x04, 0x04, 0x04, 0x04, 0x04, 0x04},
    {0x11, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E}, {0x11, 0x11, 0x11, 0x11, 0x11, 0x0A, 0x04},
    {0x11, 0x11, 0x11, 0x15, 0x15, 0x15, 0x0A}, {0x11, 0x11, 0x0A, 0x04, 0x0A, 0x11, 0x11},
    {0x11, 0x11, 0x11, 0x0A, 0x04, 0x04, 0x04}, {0x1F, 0x01, 0x02, 0x04, 0x08, 0x10, 0x1F},
    {0x00, 0x00, 0x00, 0x00, 0x00, 0x0C, 0x0C}, {0x00, 0x00, 0x00, 0x00, 0x0C, 0x04, 0x08},
    {0x00, 0x00, 0x00, 0x1F, 0x00, 0x00, 0x00}, {0x00, 0x04, 0x04, 0x1F, 0x04, 0x04, 0x00},
    {0x00, 0x00, 0x1F, 0x00, 0x1F, 0x00, 0x00}, {0x02, 0x04, 0x08, 0x08, 0x08, 0x04, 0x02},
    {0x08, 0x04, 0x02, 0x02, 0x02, 0x04, 0x08}, {0x00, 0x01, 0x02, 0x04, 0x08, 0x10, 0x00},
    {0x00, 0x0C, 0x0C, 0x00, 0x0C, 0x0C, 0x00}, {0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x1F},
    {0x00, 0x04, 0x15, 0x0E, 0x15, 0x04, 0x00}, {0x08, 0x04, 0x02, 0x01, 0x02, 0x04, 0x08},
    {0x02, 0x04, 0x08, 0x10, 0x08, 0x04, 0x02}, {0x18, 0x19, 0x02, 0x04, 0x08, 0x13, 0x03},
    {0x0E, 0x11, 0x01, 0x02, 0x04, 0x00, 0x04}, {0x04, 0x04, 0x08, 0x00, 0x00, 0x00, 0x00},
    {0x00, 0x0C, 0x0C, 0x00, 0x0C, 0x04, 0x08},
};

static const uint8_t *glyph(char ch)
{
    if (ch >= 'a' && ch <= 'z')
        ch = (char)(ch - 'a' + 'A');
    const char *at = ch ? strchr(font_chars, ch) : NULL;
    return at ? font[at - font_chars] : NULL; /* NULL: a blank (space and the unknown) */
}

static int text_width(const char *s, int scale)
{
    return (int)strlen(s) * 6 * scale;
}

/* Text from (x, y) = its top-left corner; vertical text reads bottom to top from (x, y). */
static void text(canvas *c, int x, int y, const char *s, int scale, int vertical, uint32_t rgb)
{
    for (int k = 0; s[k]; k++) {
        const uint8_t *g = glyph(s[k]);
        for (int row = 0; g && row < 7; row++)
            for (int col = 0; col < 5; col++) {
                if (!(g[row] >> (4 - col) & 1))
                    continue;
                int gx = (k * 6 + col) * scale, gy = row * scale;
                if (vertical)
                    fill_rect(c, x + gy, y - gx - scale + 1, x + gy + scale - 1, y - gx, rgb);
                else
                    fill_rect(c, x + gx, y + gy, x + gx + scale - 1, y + gy + scale - 1, rgb);
            }
    }
}

static void png_axes(canvas *c, const layout *L)
{
    int l = (int)L->left, r = (int)L->right, t = (int)L->top, b = (int)L->bottom;
    char buf[32];
    for (int i = 0; i < L->nxt; i++) {
        int x = (int)lround(px_x(L, L->xt[i]));
        fill_rect(c, x, t, x, b, GRID_RGB);
        fill_rect(c, x, b, x, b + 5, TEXT_RGB);
        snprintf(buf, sizeof buf, "%g", L->xt[i]);
        text(c, x - text_width(buf, 1) / 2, b + 10, buf, 1, 0, TEXT_RGB);
    }
    for (int i = 0; i < L->nyt; i++) {
        int y = (int)lround(px_y(L, L->yt[i]));
        fill_rect(c, l, y, r, y, GRID_RGB);
        fill_rect(c, l - 5, y, l, y, TEXT_RGB);
        snprintf(buf, sizeof buf, "%g", L->yt[i]);
        text(c, l - 9 - text_width(buf, 1), y - 3, buf, 1, 0, TEXT_RGB);
    }
    fill_rect(c, l, t, r, t, TEXT_RGB);
    fill_rect(c, l, b, r, b, TEXT_RGB);
    fill_rect(c, l, t, l, b, TEXT_RGB);
    fill_rect(c, r, t, r, b, TEXT_RGB);
    text(c, (l + r) / 2 - text_width(x_title, 1), H - 36, x_title, 2, 0, TEXT_RGB);
    text(c, 14, (t + b) / 2 + text_width(y_title, 1) / 2, y_title, 1, 1, TEXT_RGB);
}

static void png_legend(canvas *c, const vl_acc_plot *p, const layout *L)
{
    int x = (int)L->right + 24, y = (int)L->top + 4;
    for (int g = 0; g < p->n_groups && g < VL_ACC_PLOT_MAX_GROUPS; g++, y += 22) {
        fill_rect(c, x, y, x + 9, y + 9, palette[g]);
        text(c, x + 18, y + 1, p->group_names[g], 1, 0, TEXT_RGB);
    }
    fill_rect(c, x - 6, y + 4, x + 16, y + 5, FRONT_RGB);
    disc(c, x + 5, y + 5, 6, FRONT_RGB);
    disc(c, x + 5, y + 5, 3.5, 0xffffff);
    text(c, x + 24, y + 1, front_title, 1, 0, TEXT_RGB);
}

int vl_acc_plot_png(const char *path, const vl_acc_plot *p, vl_err *err)
{
    layout L;
    make_layout(p, &L);
    canvas c = {malloc((size_t)W * H * 3)};
    size_t *idx = malloc((p->n + 1) * sizeof *idx);
    if (!c.px || !idx) {
        free(c.px);
        free(idx);
        return vl_fail(err, VL_ERR_NOMEM, "%s: out of memory for the plot", path);
    }
    memset(c.px, 0xff, (size_t)W * H * 3);
    text(&c, W / 2 - text_width(p->title, 2) / 2, 18, p->title, 2, 0, TEXT_RGB);
    if (p->subtitle)
        text(&c, W / 2 - text_width(p->subtitle, 1) / 2, 44, p->subtitle, 1, 0, 0x555555);
    png_axes(&c, &L);
    size_t nf = front_order(p, idx);
    for (size_t k = 1; k < nf; k++)
        line(&c, px_x(&L, p->pts[idx[k - 1]].time_ms), px_y(&L, p->pts[idx[k - 1]].rmse),
             px_x(&L, p->pts[idx[k]].time_ms), px_y(&L, p->pts[idx[k]].rmse), 1, FRONT_RGB);
    for (int pass = 0; pass < 2; pass++)
        for (size_t i = 0; i < p->n; i++) {
            const vl_acc_point *q = &p->pts[i];
            if (!drawable(q) || !!q->on_front != pass)
                continue;
            double x = px_x(&L, q->time_ms), y = px_y(&L, q->rmse);
            disc(&c, x, y, pass ? 7 : 5, pass ? FRONT_RGB : 0xffffffu);
            disc(&c, x, y, pass ? 4.5 : 4, palette[(unsigned)q->group % VL_ACC_PLOT_MAX_GROUPS]);
        }
    double *lx = malloc((nf + 1) * 2 * sizeof *lx);
    if (lx) {
        place_labels(p, &L, idx, nf, 6, lx, lx + nf);
        for (size_t k = 0; k < nf; k++) /* text() takes the top-left corner */
            text(&c, (int)lx[k], (int)lx[nf + k] - 7, p->pts[idx[k]].label, 1, 0, TEXT_RGB);
        free(lx);
    }
    png_legend(&c, p, &L);
    int rc = vl_image_save_u8(path, c.px, W, H, 3, err);
    free(idx);
    free(c.px);
    return rc;
}
