/* The effects' part of the `voxlum accuracy` sweep: which settings it adds for a shaded
 * and a scattering scene, their labels, and none for an emission-absorption scene. */
#include <stdio.h>
#include <string.h>
#include "accuracy_sweep.h"

static int failures;

#define CHECK(cond)                                                                                \
    do {                                                                                           \
        if (!(cond)) {                                                                             \
            failures++;                                                                            \
            fprintf(stderr, "%s:%d: check failed: %s\n", __FILE__, __LINE__, #cond);               \
        }                                                                                          \
    } while (0)

static int count_kind(const vl_acc_setting *s, int n, vl_acc_kind k)
{
    int c = 0;
    for (int i = 0; i < n; i++)
        c += s[i].kind == k;
    return c;
}

/* The settings differ pairwise in something the sweep changes. */
static int all_distinct(const vl_acc_setting *s, int n)
{
    for (int i = 0; i < n; i++)
        for (int j = 0; j < i; j++)
            if (vl_acc_same_setting(&s[i].render, &s[j].render) &&
                s[i].effects.gradient_bits == s[j].effects.gradient_bits &&
                s[i].effects.light_grid == s[j].effects.light_grid)
                return 0;
    return 1;
}

static int has(const vl_acc_setting *s, int n, uint32_t bits, uint32_t grid, double step)
{
    for (int i = 0; i < n; i++)
        if (s[i].effects.gradient_bits == bits && s[i].effects.light_grid == grid &&
            s[i].render.step_vox == step)
            return 1;
    return 0;
}

int main(void)
{
    static vl_acc_setting s[VL_ACC_MAX_SETTINGS];
    vl_scene sc;

    /* emission-absorption: exactly the render sweep, every setting with the effects off */
    vl_scene_defaults(&sc);
    int n_ea = vl_acc_sweep_scene(&sc, 0, s, VL_ACC_MAX_SETTINGS);
    CHECK(n_ea == vl_acc_sweep(&sc.render, 0, (vl_acc_setting[VL_ACC_MAX_SETTINGS]){0},
                               VL_ACC_MAX_SETTINGS));
    CHECK(count_kind(s, n_ea, VL_ACC_EFFECTS) == 0);
    for (int i = 0; i < n_ea; i++)
        CHECK(!s[i].effects.shading && !s[i].effects.scattering);

    /* shading: every gradient precision at every effect step, labelled */
    vl_scene_defaults(&sc);
    sc.effects.shading = 1;
    sc.effects.specular = 0.4; /* carried into every setting */
    int n = vl_acc_sweep_scene(&sc, 0, s, VL_ACC_MAX_SETTINGS);
    CHECK(n > n_ea && n <= VL_ACC_MAX_SETTINGS && all_distinct(s, n));
    for (int i = 0; i < n; i++)
        CHECK(s[i].effects.shading && s[i].effects.specular == 0.4);
    const double steps[] = {1, 0.5, 0.25, 0.125};
    for (uint32_t b = 2; b <= 8; b += 2)
        for (int k = 0; k < 4; k++)
            CHECK(has(s, n, b, sc.effects.light_grid, steps[k]));
    int labelled = 0;
    for (int i = 0; i < n; i++)
        if (s[i].kind == VL_ACC_EFFECTS && s[i].effects.gradient_bits == 4)
            labelled += strstr(s[i].label, "gradient_bits=4") != NULL;
    CHECK(labelled == 4);
    CHECK(!strcmp(vl_acc_kind_name(VL_ACC_EFFECTS), "effects"));

    /* scattering: every light grid, and the quick sweep at two steps */
    vl_scene_defaults(&sc);
    sc.effects.scattering = 1;
    n = vl_acc_sweep_scene(&sc, 1, s, VL_ACC_MAX_SETTINGS);
    CHECK(all_distinct(s, n));
    for (uint32_t g = 1; g <= 4; g *= 2) {
        CHECK(has(s, n, sc.effects.gradient_bits, g, 0.5));
        CHECK(has(s, n, sc.effects.gradient_bits, g, 0.125));
    }
    for (int i = 0; i < n; i++)
        if (s[i].kind == VL_ACC_EFFECTS && s[i].effects.light_grid == 4)
            CHECK(strstr(s[i].label, "light_grid=4") != NULL);

    /* a full buffer stops the sweep at max */
    sc.effects.shading = 1;
    CHECK(vl_acc_sweep_scene(&sc, 0, s, 10) == 10);

    if (failures)
        fprintf(stderr, "accuracy_effects: %d check(s) failed\n", failures);
    else
        printf("accuracy_effects: ok\n");
    return failures ? 1 : 0;
}
