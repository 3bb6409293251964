/* Quadrature decoder on clean, bouncing and lossy level sequences, both directions, full-
 * and half-step; button debounce. */
#include "knob_check.h"
#include "vl_error.h"

/* Gray cycle clockwise: 00 -> 01 -> 11 -> 10 (A << 1 | B). */
static const int cycle[4] = {0, 1, 3, 2};

static int feed_state(vl_quad *q, int s)
{
    return vl_quad_feed(q, (unsigned)(s >> 1) & 1, (unsigned)s & 1);
}

/* Feeds a string of states ("0132 0") and returns the detents counted. */
static int feed_str(vl_quad *q, const char *s)
{
    int total = 0;
    for (; *s; s++)
        if (*s >= '0' && *s <= '3')
            total += feed_state(q, *s - '0');
    return total;
}

static void test_clean(void)
{
    vl_quad q;
    CHECK_EQ(vl_quad_init(&q, VL_QUAD_FULL_STEP, 0, 0), VL_OK);
    CHECK_EQ(feed_str(&q, "132"), 0); /* three quarters: not yet a detent */
    CHECK_EQ(feed_str(&q, "0"), 1);
    CHECK_EQ(feed_str(&q, "1320 1320 1320"), 3);
    CHECK_EQ(feed_str(&q, "2310"), -1);
    CHECK_EQ(feed_str(&q, "2310 2310 2310 2310"), -4);
    CHECK_EQ(q.skipped, 0);
    /* Turn half a detent and back: nothing. */
    CHECK_EQ(feed_str(&q, "1310"), 0);
    CHECK_EQ(feed_str(&q, "2320"), 0);
    /* A rest state of 11 (pull-ups): the cycle starts there. */
    CHECK_EQ(vl_quad_init(&q, VL_QUAD_FULL_STEP, 1, 1), VL_OK);
    CHECK_EQ(feed_str(&q, "2013"), 1);
    CHECK_EQ(feed_str(&q, "1023"), -1);
    CHECK_EQ(vl_quad_init(&q, 1, 0, 0), VL_ERR_ARG);
    CHECK_EQ(vl_quad_init(&q, 3, 0, 0), VL_ERR_ARG);
}

static void test_half_step(void)
{
    vl_quad q;
    vl_quad_init(&q, VL_QUAD_HALF_STEP, 0, 0);
    CHECK_EQ(feed_str(&q, "13"), 1); /* rests at 11 */
    CHECK_EQ(feed_str(&q, "20"), 1); /* and at 00 */
    CHECK_EQ(feed_str(&q, "2310"), -2);
    CHECK_EQ(feed_str(&q, "1"), 0);
    CHECK_EQ(feed_str(&q, "0"), 0);
    /* The same full cycle on a full-step encoder is one detent. */
    vl_quad_init(&q, VL_QUAD_FULL_STEP, 0, 0);
    CHECK_EQ(feed_str(&q, "13"), 0);
    CHECK_EQ(feed_str(&q, "20"), 1);
}

static void test_bounce(void)
{
    vl_quad q;
    vl_quad_init(&q, VL_QUAD_FULL_STEP, 0, 0);
    /* B chatters as it rises (0 <-> 1), then A chatters (1 <-> 3), ... */
    CHECK_EQ(feed_str(&q, "1010 1 3131 3 2323 2 0202 0"), 1);
    /* Chatter right at the detent: the boundary is crossed three times, counted once. */
    CHECK_EQ(feed_str(&q, "132 0 2 0 2 0"), 1);
    CHECK_EQ(feed_str(&q, "2 0 2 0"), 0);
    /* The same counter-clockwise. */
    CHECK_EQ(feed_str(&q, "2323 2 3 1 0101 0"), -1);
    CHECK_EQ(feed_str(&q, "231 0 1 0 1 0"), -1);
    /* Chatter only, on one line, for a long time. */
    CHECK_EQ(feed_str(&q, "1010101010101010101010"), 0);
    CHECK_EQ(feed_str(&q, "2020202020202020202020"), 0);
    CHECK_EQ(q.skipped, 0);
    /* Half-step: chatter at each rest. */
    vl_quad_init(&q, VL_QUAD_HALF_STEP, 0, 0);
    CHECK_EQ(feed_str(&q, "1 3 1 3 1 3"), 1);
    CHECK_EQ(feed_str(&q, "2 0 2 0"), 1);
    CHECK_EQ(feed_str(&q, "2 0 2 0 1 0 1 0"), 0);
}

static void test_missed_edge(void)
{
    vl_quad q;
    vl_quad_init(&q, VL_QUAD_FULL_STEP, 0, 0);
    CHECK_EQ(feed_str(&q, "1320"), 1);
    /* 01 then 10: the 11 between was never seen. Direction of travel: clockwise. */
    CHECK_EQ(feed_str(&q, "1 2 0"), 1);
    CHECK_EQ(q.skipped, 1);
    /* Counter-clockwise with the last state of the detent missed: 23 1 then 2 (jump 1->2). */
    CHECK_EQ(feed_str(&q, "2310"), -1);
    CHECK_EQ(feed_str(&q, "231"), 0);
    CHECK_EQ(feed_str(&q, "2"), -1); /* jump 1 -> 2 over 0: two steps on */
    CHECK_EQ(feed_str(&q, "3 1 0"), -1);
    /* A missed edge before any travel is held until the next step says the direction. */
    vl_quad_init(&q, VL_QUAD_FULL_STEP, 0, 0);
    CHECK_EQ(feed_str(&q, "3"), 0);
    CHECK_EQ(q.pending, 1);
    CHECK_EQ(feed_str(&q, "2"), 0);
    CHECK_EQ(feed_str(&q, "0"), 1);
    CHECK_EQ(feed_str(&q, "1320"), 1); /* still in phase with the detents */
    vl_quad_init(&q, VL_QUAD_FULL_STEP, 0, 0);
    CHECK_EQ(feed_str(&q, "3 1 0"), -1);
    CHECK_EQ(feed_str(&q, "2310"), -1);
}

static uint32_t rng_state = 12345;
static uint32_t rnd(uint32_t n)
{
    rng_state = rng_state * 1103515245u + 12345u;
    return (rng_state >> 16) % n;
}

/* Random walks: detents in random directions, each transition with random chatter
 * before it settles, sometimes a state skipped (a missed edge) in mid-run. */
static void test_random(int steps_per_detent, int with_skips)
{
    for (int run = 0; run < 200; run++) {
        vl_quad q;
        vl_quad_init(&q, steps_per_detent, 0, 0);
        int idx = 0, expect = 0, got = 0, dir = 1;
        int detents = 1 + (int)rnd(40);
        for (int d = 0; d < detents; d++) {
            int reversed = rnd(4) == 0;
            if (reversed)
                dir = -dir; /* reversals happen only at a detent */
            for (int s = 0; s < steps_per_detent; s++) {
                int next = (idx + dir + 4) & 3;
                int chatter = (int)rnd(4);
                for (int c = 0; c < chatter; c++) {
                    got += feed_state(&q, cycle[next]);
                    got += feed_state(&q, cycle[idx]);
                }
                idx = next;
                /* Skip the middle state of a detent now and then (not its first or last,
                 * and never right after a reversal). */
                if (with_skips && s == 1 && steps_per_detent == 4 && d > 0 && !reversed &&
                    rnd(3) == 0)
                    continue;
                got += feed_state(&q, cycle[idx]);
            }
            expect += dir;
        }
        if (got != expect) {
            fprintf(stderr, "random run %d (steps %d, skips %d): got %d, expected %d\n", run,
                    steps_per_detent, with_skips, got, expect);
            check_failures++;
            return;
        }
    }
}

static void test_debounce(void)
{
    vl_debounce d;
    uint64_t wait;
    vl_debounce_init(&d, 0, 5000);
    CHECK(!vl_debounce_due(&d, 100000, &wait));
    CHECK_EQ(wait, 0);
    /* Press with bounce: edges at 1000, 1100, 1300 us; stable from 1300 + 5000. */
    vl_debounce_edge(&d, 1000);
    vl_debounce_edge(&d, 1100);
    vl_debounce_edge(&d, 1300);
    CHECK(!vl_debounce_due(&d, 6000, &wait));
    CHECK_EQ(wait, 300);
    CHECK(vl_debounce_due(&d, 6300, &wait));
    CHECK_EQ(vl_debounce_settle(&d, 1), 1);
    CHECK(!vl_debounce_due(&d, 7000, NULL));
    /* More edges, and the line reads 1 again: a glitch, no event. */
    vl_debounce_edge(&d, 8000);
    vl_debounce_edge(&d, 8050);
    CHECK(vl_debounce_due(&d, 13050, NULL));
    CHECK_EQ(vl_debounce_settle(&d, 1), 0);
    /* Release with bounce; edges lost do not matter, the level read does. */
    vl_debounce_edge(&d, 20000);
    CHECK_EQ(vl_debounce_due(&d, 24999, NULL), 0);
    CHECK(vl_debounce_due(&d, 25000, NULL));
    CHECK_EQ(vl_debounce_settle(&d, 0), -1);
    /* debounce 0: every settled edge counts. */
    vl_debounce_init(&d, 1, 0);
    vl_debounce_edge(&d, 5);
    CHECK(vl_debounce_due(&d, 5, NULL));
    CHECK_EQ(vl_debounce_settle(&d, 0), -1);
}

int main(void)
{
    test_clean();
    test_half_step();
    test_bounce();
    test_missed_edge();
    test_random(VL_QUAD_FULL_STEP, 0);
    test_random(VL_QUAD_HALF_STEP, 0);
    test_random(VL_QUAD_FULL_STEP, 1);
    test_debounce();
    return check_done("test_knobs_quad");
}
