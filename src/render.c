/* The renderer: per-frame preparation, per-pixel ray setup, tiles and their accumulators. */
#include <math.h>
#include <stdatomic.h>
#include <string.h>
#include "render.h"
#include "backend.h"
#include "camera.h"
#include "cover.h"
#include "raycast.h"
#include "render_internal.h"
#include "setup.h"
#include "skip.h"
#include "tf.h"
#include "vl_alloc.h"
#include "vl_error.h"
#include "vl_fixed.h"
#include "vl_math.h"

#define COVER VL_COVER_BLOCK

struct vl_renderer {
    const vl_volume *vol;
    uint32_t max_width, max_height;
    vl_accum *accum; /* per-tile blocks: tile t's pixels are contiguous */
    vl_tf_table *tf;
    int tf_valid; /* tf holds the table for tf_source at tf->step_vox */
    vl_scene_transfer tf_source;
    vl_value_map tf_map;      /* stored values to data units, as the tables were built */
    vl_tf_step_entry *preint; /* VL_PREINT_SIZE^2 */
    vl_preint_scratch *preint_scratch;
    int preint_valid; /* preint holds the table for tf_source at preint_step */
    double preint_step;
    vl_skip skip;   /* empty-space skipping (skip.h) */
    vl_cover cover; /* orthographic views of sparse volumes (cover.h) */
    /* The shells loop's working memory: sets for a band of a tile each, claimed by the
     * thread rendering the tile (as partial buffers are), so it scales with the threads
     * and the tile, not the image */
    struct vl_tile_work {
        vl_ray_fx *rays;
        vl_shell_pixel *state;
        atomic_int busy;
    } * work;
    uint32_t n_work;
    size_t work_pixels; /* pixels per set: whole rows of the widest image */

    vl_scene_render rs;
    uint32_t tile, tiles_x, tiles_y;
    vl_setup_frame setup;      /* the camera and what every ray's set-up shares */
    const vl_backend *backend; /* chosen per frame from render.simd and the CPU */
    vl_loop_ctx ctx;
    vl_ray_loop loop;
    vl_ray_group_loop group_loop; /* front to back: VL_GROUP rays at a time */
    vl_shell_loop shells;         /* non-NULL when the scene asks for shells */
    /* The effects (effects.h): their frame constants (allocated with the renderer), the
     * normal field and the light volume (allocated when the effect is first switched on) */
    vl_effects_frame *fx;
    vl_gradient grad;
    vl_light light;
    uint64_t tf_version, light_tf_version; /* counts the transfer function's changes */
    vl_renderer_plan plan;
    uint32_t ray_stride;      /* 1, 2 or 4: pixels between the rays cast (ray_stride) */
    int prepared;             /* the last prepare went through: its stages can be kept */
    vl_compositor compositor; /* the prepared loop kind's, which skipping depends on */
};

/* Pixels per working set of the shells loop: a 64 x 64 tile, or whole rows of the widest
 * image if they are wider (a tile larger than a set is rendered a band of rows at a
 * time, the same pixels). */
#define VL_WORK_PIXELS 4096
/* Sets made by vl_renderer_create: enough for the threads of the boards (more threads
 * wait for a set; vl_renderer_set_workers makes more). */
#define VL_WORK_SETS 4

static void work_free(struct vl_tile_work *work, uint32_t n)
{
    for (uint32_t i = 0; work && i < n; i++) {
        vl_free(work[i].rays);
        vl_free(work[i].state);
    }
    vl_free(work);
}

/* n working sets in place of the renderer's: 0, or VL_ERR_NOMEM with its sets unchanged. */
static int work_alloc(vl_renderer *r, uint32_t n)
{
    struct vl_tile_work *work = vl_calloc(n, sizeof *work);
    for (uint32_t i = 0; work && i < n; i++) {
        work[i].rays = vl_calloc(r->work_pixels, sizeof *work[i].rays);
        work[i].state = vl_calloc(r->work_pixels, sizeof *work[i].state);
        if (!work[i].rays || !work[i].state) {
            work_free(work, n);
            work = NULL;
        }
    }
    if (!work)
        return VL_ERR_NOMEM;
    work_free(r->work, r->n_work);
    r->work = work;
    r->n_work = n;
    return VL_OK;
}

int vl_renderer_set_workers(vl_renderer *r, uint32_t threads)
{
    if (!threads || threads > 1024)
        return VL_ERR_ARG;
    return work_alloc(r, threads);
}

int vl_renderer_create(vl_renderer **out, const vl_volume *vol, uint32_t max_width,
                       uint32_t max_height)
{
    if (!vol || !max_width || !max_height || max_width > 16384 || max_height > 16384)
        return VL_ERR_ARG;
    /* every member starts NULL, so a partly built renderer is destroyed like a whole one */
    vl_renderer *r = vl_calloc(1, sizeof *r);
    if (!r)
        return VL_ERR_NOMEM;
    size_t pixels = (size_t)max_width * max_height;
    vl_bricks b = vl_volume_bricks(vol);
    r->accum = vl_calloc(pixels, sizeof *r->accum);
    r->tf = vl_calloc(1, sizeof *r->tf);
    r->preint = vl_calloc((size_t)VL_PREINT_SIZE * VL_PREINT_SIZE, sizeof *r->preint);
    r->preint_scratch = vl_calloc(1, sizeof *r->preint_scratch);
    r->fx = vl_calloc(1, sizeof *r->fx);
    size_t bricks = (size_t)b.n[0] * b.n[1] * b.n[2];
    int skip_rc = vl_skip_init(&r->skip, bricks);
    int cover_rc = vl_cover_init(&r->cover, bricks, max_width, max_height);
    r->work_pixels = max_width > VL_WORK_PIXELS ? max_width : VL_WORK_PIXELS;
    if (r->work_pixels > pixels)
        r->work_pixels = pixels;
    int work_rc = work_alloc(r, VL_WORK_SETS);
    if (!r->accum || !r->tf || !r->preint || !r->preint_scratch || !r->fx || skip_rc || cover_rc ||
        work_rc) {
        vl_renderer_destroy(r);
        return VL_ERR_NOMEM;
    }
    r->vol = vol;
    r->max_width = max_width;
    r->max_height = max_height;
    *out = r;
    return VL_OK;
}

size_t vl_renderer_working_bytes(const vl_renderer *r)
{
    vl_bricks b = vl_volume_bricks(r->vol);
    size_t pixels = (size_t)r->max_width * r->max_height;
    size_t bricks = (size_t)b.n[0] * b.n[1] * b.n[2];
    size_t work = r->n_work * (sizeof *r->work + r->work_pixels * (sizeof *r->work[0].rays +
                                                                   sizeof *r->work[0].state));
    return sizeof *r + pixels * sizeof *r->accum + sizeof *r->tf +
           (size_t)VL_PREINT_SIZE * VL_PREINT_SIZE * sizeof *r->preint + sizeof *r->preint_scratch +
           vl_skip_bytes(bricks) + vl_cover_bytes(&r->cover) + work;
}

void vl_renderer_destroy(vl_renderer *r)
{
    if (!r)
        return;
    work_free(r->work, r->n_work);
    vl_gradient_free(&r->grad);
    vl_light_free(&r->light);
    vl_free(r->fx);
    vl_cover_free(&r->cover);
    vl_skip_free(&r->skip);
    vl_free(r->preint_scratch);
    vl_free(r->preint);
    vl_free(r->tf);
    vl_free(r->accum);
    vl_free(r);
}

static int same_transfer(const vl_scene_transfer *a, const vl_scene_transfer *b)
{
    return a->unit_vox == b->unit_vox && a->n_points == b->n_points &&
           !memcmp(a->points, b->points, (size_t)a->n_points * sizeof a->points[0]);
}

static uint32_t unit_to_q30(double x)
{
    x = x < 0 ? 0 : x > 1 ? 1 : x;
    return (uint32_t)(x * VL_ONE_Q30 + 0.5);
}

/* Whether pixel (x, y)'s ray may see anything at all. */
static int covered(const vl_renderer *r, uint32_t x, uint32_t y)
{
    return vl_cover_covers(&r->setup.cover, x, y);
}

/* The kind of loop for render settings rs: the sampler and compositor from the preset,
 * chunks where the backend has a sampler for them and grey where the table is, except
 * where the kind cannot use them (pre-integrated segments, back to front). */
static vl_loop_kind loop_kind(const vl_scene *s, const vl_backend *b, int grey_table)
{
    const vl_scene_render *rs = &s->render;
    vl_loop_kind k;
    k.order = rs->order;
    k.sampler = rs->interpolation == VL_NEAREST      ? VL_SAMPLE_NEAREST
                : rs->precision == VL_PRECISION_FAST ? VL_SAMPLE_TRILINEAR_Q8
                                                     : VL_SAMPLE_TRILINEAR;
    k.compositor = rs->preintegrated                        ? VL_COMPOSITE_PREINT
                   : rs->precision == VL_PRECISION_FAST     ? VL_COMPOSITE_Q15_FAST
                   : rs->precision == VL_PRECISION_BALANCED ? VL_COMPOSITE_Q15
                                                            : VL_COMPOSITE_Q30;
    const vl_scene_effects *e = &s->effects;
    if (e->shading || e->scattering) {
        static const vl_compositor fx[2][2][2] = {
            {{VL_COMPOSITE_Q30, VL_COMPOSITE_SCATTER}, {VL_COMPOSITE_Q30, VL_COMPOSITE_SCATTER}},
            {{VL_COMPOSITE_SHADED, VL_COMPOSITE_SHADED_SCATTER},
             {VL_COMPOSITE_SHADED_GOP, VL_COMPOSITE_SHADED_GOP_SCATTER}}};
        k.compositor = fx[!!e->shading][!!e->gradient_opacity][!!e->scattering];
        k.chunked = b->chunk[k.sampler][0] != NULL;
        k.grey = 0; /* the lit colour is not grey */
        return k;
    }
    int plain = k.compositor == VL_COMPOSITE_PREINT || k.order == VL_BACK_TO_FRONT;
    k.chunked = !plain && b->chunk[k.sampler][0] != NULL;
    k.grey = !plain && grey_table;
    return k;
}

const char *vl_renderer_refusal(const vl_scene *s)
{
    const vl_scene_effects *e = &s->effects;
    const vl_scene_render *rs = &s->render;
    if (!e->shading && !e->scattering)
        return e->gradient_opacity ? "effects.gradient_opacity needs effects.shading = on" : NULL;
    if (rs->algorithm != VL_RAYCAST)
        return "effects (shading, scattering) need render.algorithm = raycast";
    if (rs->order != VL_FRONT_TO_BACK)
        return "effects (shading, scattering) need render.order = front-to-back";
    if (rs->precision != VL_PRECISION_HIGH)
        return "effects (shading, scattering) need render.precision = high";
    if (rs->preintegrated)
        return "effects (shading, scattering) need render.preintegrated = off";
    if (e->shading && (e->gradient_bits < 2 || e->gradient_bits > 8))
        return "effects.gradient_bits must be 2 .. 8";
    if (e->scattering && e->light_grid != 1 && e->light_grid != 2 && e->light_grid != 4)
        return "effects.light_grid must be 1, 2 or 4";
    if (e->scattering && s->camera.projection != VL_ORTHOGRAPHIC)
        return "effects.scattering needs camera.projection = orthographic";
    if (e->scattering && !(e->anisotropy > -1 && e->anisotropy < 1))
        return "effects.anisotropy must lie strictly between -1 and 1";
    return NULL;
}

/* The effects' volumes brought up to date and their frame constants (the normal field
 * and the light volume are allocated the first time their effect is switched on). */
static int prepare_effects(vl_renderer *r, const vl_scene *s, unsigned changed)
{
    const vl_scene_effects *e = &s->effects;
    const vl_camera *cam = &r->setup.cam;
    r->plan.gradient_slices = r->plan.light_slices = 0;
    r->ctx.fx = r->fx;
    if (e->shading) {
        if (!r->grad.normal && vl_gradient_init(&r->grad, r->vol))
            return VL_ERR_NOMEM;
        if (changed & VL_CHANGED_SLICES)
            r->plan.gradient_slices = vl_gradient_sync(&r->grad, r->vol, e->gradient_bits);
        vl_effects_shade_setup(r->fx, e, cam->right, cam->up, cam->forward);
        r->fx->normal = r->grad.normal;
    }
    if (!e->scattering)
        return VL_OK;
    if (!r->light.generation && vl_light_init(&r->light, r->vol))
        return VL_ERR_NOMEM;
    int rc = vl_light_reserve(&r->light, r->vol, e->light_grid);
    if (rc)
        return rc;
    double dir[3];
    vl_effects_light_dir(e, cam->right, cam->up, cam->forward, dir);
    int rebuild = r->light_tf_version != r->tf_version;
    r->light_tf_version = r->tf_version;
    r->plan.light_slices = vl_light_sync(&r->light, r->vol, cam->vox_len, r->tf, dir, rebuild);
    /* orthographic: the direction from every sample to the eye is -forward */
    double cos_theta = -(dir[0] * cam->forward[0] + dir[1] * cam->forward[1] +
                         dir[2] * cam->forward[2]);
    double p = vl_phase_hg(e->anisotropy, cos_theta);
    for (int c = 0; c < 3; c++) {
        double k = e->albedo * p * e->light_color[c];
        k = !(k > 0) ? 0 : k > 0.99 ? 0.99 : k; /* a lit colour stays below 3.99 */
        r->fx->scatter_q30[c] = (uint32_t)(k * VL_ONE_Q30 + 0.5);
    }
    r->fx->light_q15 = r->light.t_q15;
    r->fx->light_shift = r->light.shift;
    for (int a = 0; a < 3; a++)
        r->fx->light_max[a] = r->light.n[a] - 1;
    r->fx->light_stride_y = r->light.n[0];
    r->fx->light_stride_z = (size_t)r->light.n[0] * r->light.n[1];
    for (int a = 0; a < 3; a++)
        r->plan.light_cells[a] = r->light.n[a];
    return VL_OK;
}

/* Below this many voxel lengths per pixel, render.ray_density = auto casts a ray at every
 * second pixel of each axis and interpolates the others (docs/performance.md, "Fewer
 * rays than pixels", has the measurements behind it). */
#define VL_AUTO_HALF_PIXEL_VOX 0.5

/* Pixels between the rays cast along each axis, for render settings rs and camera cam:
 * what the scene asks for, or for auto a stride of 2 where an orthographic pixel is at
 * most VL_AUTO_HALF_PIXEL_VOX voxel lengths (jitter's per-pixel pattern and the shells
 * loop's bands keep every ray). */
static uint32_t ray_stride(const vl_scene_render *rs, const vl_camera *cam)
{
    if (rs->ray_stride != VL_RAYS_AUTO)
        return rs->algorithm == VL_SHELLS ? 1 : rs->ray_stride;
    int small = cam->projection == VL_ORTHOGRAPHIC &&
                cam->pixel <= VL_AUTO_HALF_PIXEL_VOX * cam->vox_len;
    return small && !rs->jitter && rs->algorithm == VL_RAYCAST ? 2 : 1;
}

/* The camera and what every ray's set-up shares, the tile grid and the ray stride. */
static int prepare_camera(vl_renderer *r, const vl_scene *s)
{
    const vl_scene_render *rs = &s->render;
    const double *sp = vl_volume_spacing(r->vol);
    vl_camera cam;
    int rc = vl_camera_setup(&cam, &s->camera, vl_volume_dims(r->vol), sp, rs->width, rs->height);
    if (rc)
        return rc;
    r->rs = *rs;
    r->ray_stride = ray_stride(rs, &cam);
    r->tile = rs->tile;
    r->tiles_x = (rs->width + rs->tile - 1) / rs->tile;
    r->tiles_y = (rs->height + rs->tile - 1) / rs->tile;
    vl_setup_frame_init(&r->setup, &cam, r->ctx.vox.dims, sp, rs->step_vox, rs->jitter);
    return VL_OK;
}

/* The transfer tables: the interior one the preset reads, and the pre-integrated one if
 * the preset asks for it; each rebuilt only if what it was built from changed. */
static void prepare_tables(vl_renderer *r, const vl_scene *s, vl_value_map map)
{
    const vl_scene_render *rs = &s->render;
    int tf_changed = !r->tf_valid || !same_transfer(&r->tf_source, &s->transfer) ||
                     map.offset != r->tf_map.offset || map.scale != r->tf_map.scale;
    /* only the interior table the preset reads (a preset change builds its own) */
    vl_tf_interior interior = rs->preintegrated                        ? VL_TF_STEP30
                              : rs->precision == VL_PRECISION_FAST     ? VL_TF_FAST16
                              : rs->precision == VL_PRECISION_BALANCED ? VL_TF_STEP16
                                                                       : VL_TF_STEP30;
    if (tf_changed || r->tf->step_vox != rs->step_vox || r->tf->interior != interior) {
        vl_tf_table_build(r->tf, &s->transfer, map, rs->step_vox, interior);
        r->tf_source = s->transfer;
        r->tf_map = map;
        r->tf_valid = 1;
        if (tf_changed) {
            r->preint_valid = 0;
            r->tf_version++;
        }
    }
    if (rs->preintegrated && (!r->preint_valid || r->preint_step != rs->step_vox)) {
        vl_tf_preint_build(r->preint, r->preint_scratch, &s->transfer, map, rs->step_vox);
        r->preint_step = rs->step_vox;
        r->preint_valid = 1;
    }
}

/* The backend, the loop kind and the loop context's frame constants. */
static int prepare_loops(vl_renderer *r, const vl_scene *s, vl_compositor *compositor)
{
    const vl_scene_render *rs = &s->render;
    r->backend = vl_backend_choose(rs->simd);
    vl_loop_kind kind = loop_kind(s, r->backend, r->tf->grey);
    const vl_loops *loops = vl_loops_find(kind);
    if (!loops || (rs->algorithm == VL_SHELLS && !loops->shells))
        return VL_ERR_UNSUPPORTED; /* shells composite front to back only */
    r->loop = loops->ray;
    r->group_loop = loops->group;
    r->shells = rs->algorithm == VL_SHELLS ? loops->shells : NULL;
    r->ctx.chunk[0] =
        r->backend->chunk[kind.sampler][r->ctx.vox.u8 ? VL_LAYOUT_ROWS8 : VL_LAYOUT_ROWS16];
    r->ctx.chunk[1] = r->backend->chunk[kind.sampler][VL_LAYOUT_ZPAIRS];
    r->ctx.tf = r->tf;
    r->ctx.preint = r->preint;
    r->ctx.t_stop_q30 = (uint32_t)(rs->termination * VL_ONE_Q30);
    for (int c = 0; c < 3; c++)
        r->ctx.background_q30[c] = unit_to_q30(rs->background[c]);
    r->plan.loop = loops->name;
    r->plan.backend = r->backend->name;
    *compositor = kind.compositor;
    return VL_OK;
}

int vl_renderer_prepare(vl_renderer *r, const vl_scene *s)
{
    return vl_renderer_prepare_changed(r, s, VL_CHANGED_ALL);
}

int vl_renderer_prepare_changed(vl_renderer *r, const vl_scene *s, unsigned changed)
{
    const vl_scene_render *rs = &s->render;
    if (vl_renderer_refusal(s))
        return VL_ERR_UNSUPPORTED;
    int stride_ok = rs->ray_stride == VL_RAYS_AUTO || rs->ray_stride == 1 || rs->ray_stride == 2 ||
                    rs->ray_stride == 4;
    if (rs->width > r->max_width || rs->height > r->max_height || !rs->tile || !stride_ok ||
        !(rs->step_vox > 0) || !(s->transfer.unit_vox > 0) ||
        !(rs->termination >= 0 && rs->termination < 1) || (changed & ~VL_CHANGED_ALL))
        return VL_ERR_ARG;
    /* the transfer function speaks data units (the scene's rescale of the stored values) */
    vl_value_map map;
    if (vl_tf_data_map(&s->volume, vl_volume_map(r->vol), &map))
        return VL_ERR_ARG;
    if (!r->prepared || (changed & VL_CHANGED_RENDER))
        changed = VL_CHANGED_ALL; /* the render settings reach every stage */
    if (!changed)
        return VL_OK;
    r->prepared = 0; /* until this prepare has gone through */
    r->ctx.vox = vl_volume_voxels(r->vol);
    if (changed & VL_CHANGED_CAMERA) {
        int rc = prepare_camera(r, s);
        if (rc)
            return rc;
    }
    r->ctx.steps.valid = 0;
    if (r->setup.cam.projection == VL_ORTHOGRAPHIC)
        vl_chunk_steps_set(&r->ctx.steps, r->setup.dir_step_q32, r->ctx.vox.stride_y,
                           r->ctx.vox.stride_z);
    if (changed & VL_CHANGED_TRANSFER)
        prepare_tables(r, s, map);
    int rc = prepare_loops(r, s, &r->compositor);
    if (rc)
        return rc;
    vl_bricks bricks = vl_volume_bricks(r->vol);
    r->ctx.brick_skip = r->skip.skip;
    r->ctx.brick_stride_y = bricks.n[0];
    r->ctx.brick_stride_z = (size_t)bricks.n[0] * bricks.n[1];
    if (changed & (VL_CHANGED_TRANSFER | VL_CHANGED_SLICES))
        r->ctx.invisible_below_q16 = vl_skip_update(&r->skip, bricks, r->tf, r->compositor,
                                                    rs->skip_empty);
    const double *sp = vl_volume_spacing(r->vol);
    vl_cover_input ci = {&r->setup.cam, rs->width,  rs->height,
                         r->tile,       r->tiles_y, bricks,
                         r->skip.skip,  sp,         r->backend->cover_brick};
    vl_cover_prepare(&r->cover, &ci);
    r->setup.cover = vl_cover_get_view(&r->cover);
    rc = prepare_effects(r, s, changed);
    r->prepared = rc == VL_OK;
    return rc;
}

vl_renderer_plan vl_renderer_get_plan(const vl_renderer *r)
{
    return r->plan;
}

uint32_t vl_renderer_tile_count(const vl_renderer *r)
{
    return r->tiles_x * r->tiles_y;
}

vl_area vl_renderer_tile_area(const vl_renderer *r, uint32_t tile)
{
    vl_area a;
    a.x = (tile % r->tiles_x) * r->tile;
    a.y = (tile / r->tiles_x) * r->tile;
    a.width = r->rs.width - a.x < r->tile ? r->rs.width - a.x : r->tile;
    a.height = r->rs.height - a.y < r->tile ? r->rs.height - a.y : r->tile;
    return a;
}

/* Tiles are stored band by band: the bands above, then the tiles to the left in this band. */
static vl_accum *tile_accum(const vl_renderer *r, const vl_area *a)
{
    return r->accum + (size_t)a->y * r->rs.width + (size_t)a->x * a->height;
}

static void background_pixel(const vl_renderer *r, vl_accum *acc)
{
    for (int c = 0; c < 3; c++)
        acc->c_q30[c] = r->ctx.background_q30[c];
    acc->t_q30 = VL_ONE_Q30;
}

/* Above every mask of VL_SETUP_LANES_MAX lanes' hits (16 is one: lane 4 alone). */
#define NO_LANES (1u << VL_SETUP_LANES_MAX)

/* Pixels x .. x + lanes - 1 of row y in tile a set up at once where the backend can (the
 * widest of its set-ups that fits in the row): a bit per pixel that casts a ray
 * (covered, and hitting the box), *lanes of them; or NO_LANES where they are to be set
 * up one by one. ray has room for VL_SETUP_LANES_MAX. */
static unsigned lanes_setup(const vl_renderer *r, const vl_area *a, uint32_t x, uint32_t y,
                            vl_ray_fx *const ray[VL_SETUP_LANES_MAX], unsigned *lanes)
{
    if (!r->setup.lanes_ok)
        return NO_LANES;
    const vl_setup_lanes *sl = r->backend->setup_lanes;
    int w = 0;
    while (w < 2 && sl[w].lanes && x + sl[w].lanes > a->width)
        w++;
    if (w == 2 || !sl[w].lanes)
        return NO_LANES;
    *lanes = sl[w].lanes;
    unsigned cover = 0;
    if ((a->x + x) % COVER == 0 && *lanes % COVER == 0) { /* a block at a time */
        for (unsigned l = 0; l < *lanes; l += COVER)
            cover |= (covered(r, a->x + x + l, a->y + y) ? (1u << COVER) - 1 : 0u) << l;
    } else {
        for (unsigned l = 0; l < *lanes; l++)
            cover |= (unsigned)covered(r, a->x + x + l, a->y + y) << l;
    }
    if (!cover)
        return 0;
    return cover & sl[w].fn(&r->setup, a->x + x, a->y + y, ray);
}

/* Every ray of a tile, laid out like its accumulators; a miss has no samples. */
static void tile_rays(const vl_renderer *r, const vl_area *a, vl_ray_fx *rays)
{
    for (uint32_t y = 0, i = 0; y < a->height; y++)
        for (uint32_t x = 0; x < a->width;) {
            vl_ray_fx *run[8]; /* (those past the tile's end are never written) */
            for (uint32_t l = 0; l < 8; l++)
                run[l] = &rays[i + (x + l < a->width ? l : 0)];
            unsigned lanes, hits = lanes_setup(r, a, x, y, run, &lanes);
            if (hits != NO_LANES) {
                for (unsigned l = 0; l < lanes; l++)
                    if (!(hits >> l & 1))
                        vl_ray_none(&rays[i + l]);
                x += lanes, i += lanes;
                continue;
            }
            if (!covered(r, a->x + x, a->y + y) ||
                !r->backend->setup_ray(&r->setup, a->x + x, a->y + y, &rays[i]))
                vl_ray_none(&rays[i]);
            x++, i++;
        }
}

/* A working set no other thread holds (waiting for one if every set is held: more threads
 * than vl_renderer_set_workers said). */
static struct vl_tile_work *work_claim(vl_renderer *r)
{
    for (uint32_t i = 0;; i = i + 1 < r->n_work ? i + 1 : 0) {
        int expected = 0;
        if (atomic_load_explicit(&r->work[i].busy, memory_order_relaxed) == 0 &&
            atomic_compare_exchange_strong_explicit(&r->work[i].busy, &expected, 1,
                                                    memory_order_acquire, memory_order_relaxed))
            return &r->work[i];
    }
}

/* The tile by the shells loop, in bands of whole rows that fit in a working set. */
static uint64_t render_tile_shells(vl_renderer *r, const vl_area *a)
{
    vl_accum *acc = tile_accum(r, a);
    struct vl_tile_work *w = work_claim(r);
    uint32_t rows = (uint32_t)(r->work_pixels / a->width);
    uint64_t taken = 0;
    for (uint32_t y = 0; y < a->height; y += rows) {
        vl_area band = {a->x, a->y + y, a->width, a->height - y < rows ? a->height - y : rows};
        uint32_t n = band.width * band.height;
        tile_rays(r, &band, w->rays);
        taken += r->shells(&r->ctx, w->rays, n, w->state, acc + (size_t)y * a->width);
    }
    atomic_store_explicit(&w->busy, 0, memory_order_release);
    return taken;
}

/* Whether a tile casts the ray of its pixel i of n along an axis, at a power-of-two
 * stride s: every s-th pixel from the tile's first, and its last (so that every pixel
 * lies between two cast ones of its own tile, and tiles need nothing of each other). */
static int ray_cast_at(uint32_t i, uint32_t n, uint32_t s)
{
    return (i & (s - 1)) == 0 || i + 1 == n;
}

/* The pixel w_q16 / 2^16 of the way from p to q (w_q16 <= 2^16), channel by channel,
 * rounded to nearest: the weighted sum stays below 2^30 * 2^16 + 2^15 < 2^47. */
static void accum_lerp(vl_accum *out, const vl_accum *p, const vl_accum *q, uint32_t w_q16)
{
    uint32_t v_q16 = 65536u - w_q16;
    for (int c = 0; c < 3; c++)
        out->c_q30[c] =
            (uint32_t)(((uint64_t)p->c_q30[c] * v_q16 + (uint64_t)q->c_q30[c] * w_q16 + 32768u) >>
                       16);
    out->t_q30 = (uint32_t)(((uint64_t)p->t_q30 * v_q16 + (uint64_t)q->t_q30 * w_q16 + 32768u) >>
                            16);
}

/* Pixel i of n between the cast pixels i0 < i < i1 around it at stride s, and its weight
 * towards i1 (Q16, rounded to nearest). */
static uint32_t ray_between(uint32_t i, uint32_t n, uint32_t s, uint32_t *i0, uint32_t *i1)
{
    *i0 = i & ~(s - 1);
    *i1 = *i0 + s < n - 1 ? *i0 + s : n - 1;
    uint32_t d = *i1 - *i0;
    return (((i - *i0) << 16) + d / 2) / d;
}

/* Tile a with rays only where ray_cast_at says, on both axes; the pixels between them
 * interpolated bilinearly from their accumulators: along the cast rows first, then down
 * every column. */
static uint64_t render_tile_sparse(vl_renderer *r, const vl_area *a)
{
    const uint32_t s = r->ray_stride, w = a->width, h = a->height;
    vl_accum *acc = tile_accum(r, a), *held_acc[VL_GROUP];
    vl_ray_fx slot[VL_GROUP];
    const vl_ray_fx *held_ray[VL_GROUP];
    uint64_t taken = 0;
    int held = 0;
    for (uint32_t y = 0; y < h; y++) {
        if (!ray_cast_at(y, h, s))
            continue;
        for (uint32_t x = 0; x < w; x = x + 1 == w ? w : x + s < w ? x + s : w - 1) {
            vl_accum *p = acc + (size_t)y * w + x;
            vl_ray_fx *ray = &slot[held]; /* slots 0 .. held - 1 wait for their group */
            if (!covered(r, a->x + x, a->y + y) ||
                !r->backend->setup_ray(&r->setup, a->x + x, a->y + y, ray)) {
                background_pixel(r, p);
            } else if (!r->group_loop) {
                taken += r->loop(&r->ctx, ray, p);
            } else {
                held_ray[held] = ray;
                held_acc[held++] = p;
                if (held == VL_GROUP) {
                    taken += r->group_loop(&r->ctx, held_ray, held_acc);
                    held = 0;
                }
            }
        }
    }
    for (int k = 0; k < held; k++)
        taken += r->loop(&r->ctx, held_ray[k], held_acc[k]);
    for (uint32_t y = 0; y < h; y++) {
        vl_accum *row = acc + (size_t)y * w;
        if (!ray_cast_at(y, h, s))
            continue;
        for (uint32_t x = 0; x < w; x++) {
            if (ray_cast_at(x, w, s))
                continue;
            uint32_t x0, x1, wt_q16 = ray_between(x, w, s, &x0, &x1);
            accum_lerp(&row[x], &row[x0], &row[x1], wt_q16);
        }
    }
    for (uint32_t y = 0; y < h; y++) {
        if (ray_cast_at(y, h, s))
            continue;
        uint32_t y0, y1, wt_q16 = ray_between(y, h, s, &y0, &y1);
        vl_accum *row = acc + (size_t)y * w;
        const vl_accum *row0 = acc + (size_t)y0 * w, *row1 = acc + (size_t)y1 * w;
        for (uint32_t x = 0; x < w; x++)
            accum_lerp(&row[x], &row0[x], &row1[x], wt_q16);
    }
    return taken;
}

uint64_t vl_renderer_render_tile(vl_renderer *r, uint32_t tile)
{
    vl_area a = vl_renderer_tile_area(r, tile);
    vl_cover_bands(&r->cover, tile / r->tiles_x);
    if (r->shells)
        return render_tile_shells(r, &a);
    if (r->ray_stride > 1)
        return render_tile_sparse(r, &a);
    vl_accum *acc = tile_accum(r, &a), *held_acc[VL_GROUP];
    uint64_t taken = 0;
    /* rays waiting for a full group, in slots the next pixels' set-up leaves alone */
    vl_ray_fx slot[VL_GROUP + 7];
    const vl_ray_fx *held_ray[VL_GROUP];
    int held = 0;
    for (uint32_t y = 0; y < a.height; y++)
        for (uint32_t x = 0; x < a.width;) {
            vl_ray_fx *free_slot[8];
            for (int i = 0, n = 0; n < 8; i++) {
                int busy = 0;
                for (int k = 0; k < held; k++)
                    busy |= held_ray[k] == &slot[i];
                if (!busy)
                    free_slot[n++] = &slot[i];
            }
            unsigned lanes, hits = lanes_setup(r, &a, x, y, free_slot, &lanes);
            if (hits == NO_LANES) {
                hits = covered(r, a.x + x, a.y + y) &&
                       r->backend->setup_ray(&r->setup, a.x + x, a.y + y, free_slot[0]);
                lanes = 1;
            }
            for (unsigned l = 0; l < lanes; l++, x++, acc++) {
                if (!(hits >> l & 1)) {
                    background_pixel(r, acc);
                } else if (!r->group_loop) {
                    taken += r->loop(&r->ctx, free_slot[l], acc);
                } else {
                    held_ray[held] = free_slot[l];
                    held_acc[held++] = acc;
                    if (held == VL_GROUP) {
                        taken += r->group_loop(&r->ctx, held_ray, held_acc);
                        held = 0;
                    }
                }
            }
        }
    for (int k = 0; k < held; k++)
        taken += r->loop(&r->ctx, held_ray[k], held_acc[k]);
    return taken;
}

int vl_renderer_setup_plain(const vl_renderer *r, uint32_t x, uint32_t y, vl_ray_fx *ray)
{
    return vl_setup_ray_plain(&r->setup, x, y, ray, 1);
}

int vl_renderer_setup_whole(const vl_renderer *r, uint32_t x, uint32_t y, vl_ray_fx *ray)
{
    return vl_setup_ray_plain(&r->setup, x, y, ray, 0);
}

int vl_renderer_covered(const vl_renderer *r, uint32_t x, uint32_t y)
{
    return covered(r, x, y);
}

void vl_renderer_cover_tiles(vl_renderer *r)
{
    for (uint32_t ty = 0; ty < r->tiles_y; ty++)
        vl_cover_bands(&r->cover, ty);
}

int vl_renderer_brick_visible(const vl_renderer *r, const int64_t p_q32[3])
{
    size_t b = (size_t)(p_q32[0] >> (32 + VL_BRICK_SHIFT)) +
               (size_t)(p_q32[1] >> (32 + VL_BRICK_SHIFT)) * r->ctx.brick_stride_y +
               (size_t)(p_q32[2] >> (32 + VL_BRICK_SHIFT)) * r->ctx.brick_stride_z;
    return r->ctx.brick_skip[b] == 0;
}

/* The backend's set-up of `lanes` pixels at once, where it has one and the frame allows. */
static int setup_lanes_hook(const vl_renderer *r, unsigned lanes, uint32_t x, uint32_t y,
                            vl_ray_fx *const ray[])
{
    for (int w = 0; w < 2 && r->setup.lanes_ok; w++)
        if (r->backend->setup_lanes[w].lanes == lanes)
            return (int)r->backend->setup_lanes[w].fn(&r->setup, x, y, ray);
    return -1;
}

int vl_renderer_setup_quad(const vl_renderer *r, uint32_t x, uint32_t y, vl_ray_fx *const ray[4])
{
    return setup_lanes_hook(r, 4, x, y, ray);
}

int vl_renderer_setup_eight(const vl_renderer *r, uint32_t x, uint32_t y, vl_ray_fx *const ray[8])
{
    return setup_lanes_hook(r, 8, x, y, ray);
}

uint64_t vl_renderer_nominal_samples(const vl_renderer *r)
{
    uint64_t n = 0;
    vl_ray_fx ray;
    for (uint32_t y = 0; y < r->rs.height; y++)
        for (uint32_t x = 0; x < r->rs.width; x++)
            if (vl_setup_ray_plain(&r->setup, x, y, &ray, 0))
                n += ray.n + (ray.end_len_q16[0] != 0) + (ray.end_len_q16[1] != 0);
    return n;
}

const vl_accum *vl_renderer_pixel(const vl_renderer *r, uint32_t x, uint32_t y)
{
    vl_area a = vl_renderer_tile_area(r, (y / r->tile) * r->tiles_x + x / r->tile);
    return tile_accum(r, &a) + (size_t)(y - a.y) * a.width + (x - a.x);
}

void vl_renderer_read_float(const vl_renderer *r, float *rgb)
{
    for (uint32_t y = 0; y < r->rs.height; y++)
        for (uint32_t x = 0; x < r->rs.width; x++) {
            const vl_accum *p = vl_renderer_pixel(r, x, y);
            for (int c = 0; c < 3; c++)
                *rgb++ = (float)((double)p->c_q30[c] / VL_ONE_Q30);
        }
}

int vl_renderer_dither(const vl_renderer *r)
{
    return r->rs.dither;
}
