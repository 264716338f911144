/*
 * McGhee's gait theory in integers: see gait.h and docs/theory.md.
 *
 * Everything here is O(n*k) or better with n <= 16 rows and k <= 8 legs, uses no heap and
 * no floating point, and keeps intermediates in 64 bits so that any table whose cycle time
 * fits in 32 bits is handled exactly.
 */
#include "locomata/gait.h"

#include <stddef.h>

#include "locomata/hal.h"

/* ---- small helpers ---------------------------------------------------------------- */

static bool leg_raised(lm_row row, unsigned leg_index)
{
    return ((unsigned)row >> leg_index) & 1u;
}

static unsigned prev_row(unsigned r, unsigned n)
{
    return (r + n - 1u) % n;
}

static unsigned popcount8(unsigned v)
{
    unsigned c = 0;
    for (; v != 0u; v &= v - 1u) {
        c++;
    }
    return c;
}

static uint64_t gcd64(uint64_t a, uint64_t b)
{
    while (b != 0u) {
        uint64_t t = a % b;
        a = b;
        b = t;
    }
    return a;
}

/* num/den reduced; den > 0 and num <= den <= UINT32_MAX by the callers' construction. */
static lm_frac frac_reduced(uint64_t num, uint64_t den)
{
    uint64_t g = gcd64(num, den);
    lm_frac f;
    if (num == 0u) {
        f.num = 0u;
        f.den = 1u;
        return f;
    }
    f.num = (uint32_t)(num / g);
    f.den = (uint32_t)(den / g);
    return f;
}

/* The row index at which leg `leg_index` goes from 1 (previous row) to 0 (this row), i.e.
 * where its support phase begins.  The table must be valid (exactly one such row). */
static unsigned touchdown_row(const lm_gait *g, unsigned leg_index)
{
    unsigned n = g->rows;
    for (unsigned r = 0; r < n; r++) {
        if (!leg_raised(g->row[r], leg_index) && leg_raised(g->row[prev_row(r, n)], leg_index)) {
            return r;
        }
    }
    return 0u; /* unreachable for a valid table */
}

/* Start time of every row (S_r = t_0 + ... + t_{r-1}) and the cycle time, in 64 bits. */
static uint64_t row_starts(const lm_gait *g, uint64_t start[LM_GAIT_MAX_ROWS])
{
    uint64_t s = 0;
    for (unsigned r = 0; r < g->rows; r++) {
        start[r] = s;
        s += g->duration[r];
    }
    return s;
}

/* 0-duration (time in support) of every leg. */
static void zero_durations(const lm_gait *g, uint64_t tau0[LM_GAIT_MAX_LEGS])
{
    for (unsigned i = 0; i < g->legs; i++) {
        tau0[i] = 0;
        for (unsigned r = 0; r < g->rows; r++) {
            if (!leg_raised(g->row[r], i)) {
                tau0[i] += g->duration[r];
            }
        }
    }
}

static void set_where(lm_gait_where *where, unsigned row, unsigned leg)
{
    if (where != NULL) {
        where->row = (uint8_t)row;
        where->leg = (uint8_t)leg;
    }
}

static bool is_valid(const lm_gait *g)
{
    return lm_gait_validate(g, NULL) == LM_OK;
}

/* ---- validation (Definition 3) ---------------------------------------------------- */

lm_err lm_gait_validate(const lm_gait *g, lm_gait_where *where)
{
    set_where(where, 0u, 0u);
    if (g == NULL) {
        return LM_E_NULL;
    }
    unsigned k = g->legs;
    unsigned n = g->rows;
    if (k < 1u || k > LM_GAIT_MAX_LEGS) {
        return LM_E_LEGS_RANGE;
    }
    if (n < 1u || n > 2u * k) {
        return LM_E_ROWS_RANGE;
    }
    unsigned mask = (1u << k) - 1u;
    for (unsigned r = 0; r < n; r++) {
        if (((unsigned)g->row[r] & ~mask) != 0u) {
            set_where(where, r, 0u);
            return LM_E_ROW_BITS;
        }
    }
    for (unsigned r = 0; r < n; r++) {
        if (g->duration[r] == 0u) {
            set_where(where, r, 0u);
            return LM_E_ZERO_DURATION;
        }
    }
    /* The first row follows the last: row 0 is compared with row n-1 (for n = 1, itself). */
    for (unsigned r = 0; r < n; r++) {
        if (g->row[r] == g->row[prev_row(r, n)]) {
            set_where(where, r, 0u);
            return LM_E_EQUAL_NEIGHBOURS;
        }
    }
    /* In a cyclic binary sequence the 0->1 and 1->0 changes alternate, so counting the
     * 0->1 changes (lifts) decides both "never changes" (0) and "more than once" (> 1). */
    unsigned lifts[LM_GAIT_MAX_LEGS];
    unsigned second_lift_row[LM_GAIT_MAX_LEGS];
    for (unsigned i = 0; i < k; i++) {
        lifts[i] = 0;
        second_lift_row[i] = 0;
        for (unsigned r = 0; r < n; r++) {
            if (leg_raised(g->row[r], i) && !leg_raised(g->row[prev_row(r, n)], i)) {
                lifts[i]++;
                if (lifts[i] == 2u) {
                    second_lift_row[i] = r;
                }
            }
        }
    }
    for (unsigned i = 0; i < k; i++) {
        if (lifts[i] == 0u) {
            set_where(where, 0u, i + 1u);
            return LM_E_LEG_NEVER_CHANGES;
        }
    }
    for (unsigned i = 0; i < k; i++) {
        if (lifts[i] > 1u) {
            set_where(where, second_lift_row[i], i + 1u);
            return LM_E_LEG_CHANGES_TWICE;
        }
    }
    return LM_OK;
}

/* ---- canonical form (Definition 4) ------------------------------------------------- */

bool lm_gait_is_canonical(const lm_gait *g)
{
    LM_ASSERT(g != NULL && g->rows > 0u);
    if (g == NULL || g->rows == 0u) {
        return false;
    }
    return !leg_raised(g->row[0], 0u) && leg_raised(g->row[g->rows - 1u], 0u);
}

lm_err lm_gait_canonicalize(const lm_gait *in, lm_gait *out)
{
    if (in == NULL || out == NULL) {
        return LM_E_NULL;
    }
    lm_err e = lm_gait_validate(in, NULL);
    if (e != LM_OK) {
        return e;
    }
    /* Leg 1 goes 1 -> 0 exactly once: the row where it does so becomes row 0.  Row 0 then
     * starts with 0 and the row before it (now the last) starts with 1, and no other rotation
     * has both properties, so the canonical form is unique. */
    unsigned shift = touchdown_row(in, 0u);
    lm_gait tmp = *in;
    for (unsigned r = 0; r < in->rows; r++) {
        unsigned src = (r + shift) % in->rows;
        tmp.row[r] = in->row[src];
        tmp.duration[r] = in->duration[src];
    }
    *out = tmp;
    return LM_OK;
}

/* ---- Theorem 3 ---------------------------------------------------------------------- */

lm_err lm_gait_cycle_ticks(const lm_gait *g, uint32_t *tau)
{
    if (g == NULL || tau == NULL) {
        return LM_E_NULL;
    }
    if (g->rows > LM_GAIT_MAX_ROWS) {
        return LM_E_ROWS_RANGE;
    }
    uint64_t start[LM_GAIT_MAX_ROWS];
    uint64_t total = row_starts(g, start);
    if (total > UINT32_MAX) {
        return LM_E_OVERFLOW;
    }
    *tau = (uint32_t)total;
    return LM_OK;
}

lm_err lm_gait_to_formula(const lm_gait *g, lm_formula *f, uint32_t *tau_ticks)
{
    if (g == NULL || f == NULL) {
        return LM_E_NULL;
    }
    lm_err e = lm_gait_validate(g, NULL);
    if (e != LM_OK) {
        return e;
    }
    uint64_t start[LM_GAIT_MAX_ROWS];
    uint64_t tau = row_starts(g, start);
    if (tau > UINT32_MAX) {
        return LM_E_OVERFLOW;
    }
    uint64_t tau0[LM_GAIT_MAX_LEGS];
    zero_durations(g, tau0);
    /* Definition 8: d_i is measured from leg 1's 1-to-0 transition to the following 1-to-0
     * transition of leg i, so it lies in [0, tau). */
    uint64_t t1 = start[touchdown_row(g, 0u)];
    lm_formula out;
    out.legs = g->legs;
    for (unsigned i = 0; i < LM_GAIT_MAX_LEGS; i++) {
        out.beta[i] = frac_reduced(0u, 1u);
        out.phi[i] = frac_reduced(0u, 1u);
    }
    for (unsigned i = 0; i < g->legs; i++) {
        uint64_t ti = start[touchdown_row(g, i)];
        uint64_t d = (ti + tau - t1) % tau;
        out.beta[i] = frac_reduced(tau0[i], tau);
        out.phi[i] = frac_reduced(d, tau);
    }
    *f = out;
    if (tau_ticks != NULL) {
        *tau_ticks = (uint32_t)tau;
    }
    return LM_OK;
}

/* value = frac * tau if it is a whole number (and fits), else an error. */
static lm_err frac_times(lm_frac fr, uint32_t tau, uint32_t *value)
{
    uint64_t prod = (uint64_t)fr.num * tau;
    if (prod % fr.den != 0u) {
        return LM_E_NOT_REPRESENTABLE;
    }
    *value = (uint32_t)(prod / fr.den); /* <= tau because num <= den */
    return LM_OK;
}

lm_err lm_gait_from_formula(const lm_formula *f, uint32_t tau_ticks, lm_gait *out)
{
    if (f == NULL || out == NULL) {
        return LM_E_NULL;
    }
    unsigned k = f->legs;
    if (k < 1u || k > LM_GAIT_MAX_LEGS) {
        return LM_E_LEGS_RANGE;
    }
    if (tau_ticks == 0u) {
        return LM_E_NOT_REPRESENTABLE;
    }
    for (unsigned i = 0; i < k; i++) {
        lm_frac b = f->beta[i];
        lm_frac p = f->phi[i];
        if (b.den == 0u || b.num == 0u || b.num >= b.den) {
            return LM_E_BAD_FORMULA;
        }
        if (i > 0u && (p.den == 0u || p.num >= p.den)) {
            return LM_E_BAD_FORMULA;
        }
    }
    uint32_t support[LM_GAIT_MAX_LEGS];
    uint32_t down[LM_GAIT_MAX_LEGS];
    for (unsigned i = 0; i < k; i++) {
        lm_err e = frac_times(f->beta[i], tau_ticks, &support[i]);
        if (e != LM_OK) {
            return e;
        }
        if (i == 0u) {
            down[i] = 0u; /* the time origin is leg 1's 1-to-0 transition */
        } else {
            e = frac_times(f->phi[i], tau_ticks, &down[i]);
            if (e != LM_OK) {
                return e;
            }
        }
    }
    /* Event times in [0, tau): each leg touches down at d_i and lifts at d_i + tau0_i. */
    uint32_t ev[2u * LM_GAIT_MAX_LEGS];
    unsigned nev = 0;
    for (unsigned i = 0; i < k; i++) {
        uint32_t lift = (uint32_t)(((uint64_t)down[i] + support[i]) % tau_ticks);
        uint32_t cand[2] = {down[i], lift};
        for (unsigned c = 0; c < 2u; c++) {
            bool seen = false;
            for (unsigned j = 0; j < nev; j++) {
                seen = seen || (ev[j] == cand[c]);
            }
            if (!seen) {
                /* insertion into the sorted list */
                unsigned pos = nev;
                while (pos > 0u && ev[pos - 1u] > cand[c]) {
                    ev[pos] = ev[pos - 1u];
                    pos--;
                }
                ev[pos] = cand[c];
                nev++;
            }
        }
    }
    /* ev[0] == 0 because leg 1 touches down at 0.  Each interval between successive events
     * is one row; the state is read at the interval's start. */
    lm_gait g;
    g.legs = (uint8_t)k;
    g.rows = (uint8_t)nev;
    for (unsigned r = 0; r < LM_GAIT_MAX_ROWS; r++) {
        g.row[r] = 0u;
        g.duration[r] = 0u;
    }
    for (unsigned r = 0; r < nev; r++) {
        uint32_t t = ev[r];
        uint32_t end = (r + 1u < nev) ? ev[r + 1u] : tau_ticks;
        unsigned bits = 0;
        for (unsigned i = 0; i < k; i++) {
            uint32_t since_down = (uint32_t)(((uint64_t)t + tau_ticks - down[i]) % tau_ticks);
            if (since_down >= support[i]) {
                bits |= 1u << i;
            }
        }
        g.row[r] = (lm_row)bits;
        g.duration[r] = end - t;
    }
    *out = g;
    return LM_OK;
}

/* ---- properties --------------------------------------------------------------------- */

bool lm_gait_is_connected(const lm_gait *g)
{
    LM_ASSERT(g != NULL);
    if (g == NULL || !is_valid(g)) {
        return false;
    }
    for (unsigned r = 0; r < g->rows; r++) {
        unsigned diff = (unsigned)g->row[r] ^ (unsigned)g->row[prev_row(r, g->rows)];
        if (popcount8(diff) != 1u) {
            return false;
        }
    }
    return true;
}

bool lm_gait_is_singular(const lm_gait *g)
{
    LM_ASSERT(g != NULL);
    if (g == NULL || !is_valid(g)) {
        return false;
    }
    return !lm_gait_is_connected(g);
}

uint8_t lm_gait_min_support(const lm_gait *g, uint8_t *row)
{
    LM_ASSERT(g != NULL);
    if (row != NULL) {
        *row = 0u;
    }
    if (g == NULL || !is_valid(g)) {
        return 0u;
    }
    unsigned best = g->legs;
    for (unsigned r = 0; r < g->rows; r++) {
        unsigned down = g->legs - popcount8((unsigned)g->row[r]);
        if (down < best) {
            best = down;
            if (row != NULL) {
                *row = (uint8_t)r;
            }
        }
    }
    return (uint8_t)best;
}

bool lm_gait_is_markov(const lm_gait *g, lm_row *witness)
{
    LM_ASSERT(g != NULL);
    if (g == NULL || !is_valid(g)) {
        return false;
    }
    unsigned n = g->rows;
    for (unsigned r = 0; r < n; r++) {
        lm_row pred = g->row[prev_row(r, n)];
        for (unsigned q = 0; q < n; q++) {
            if (g->row[q] == g->row[r] && g->row[prev_row(q, n)] != pred) {
                if (witness != NULL) {
                    *witness = g->row[r];
                }
                return false;
            }
        }
    }
    return true;
}

lm_err lm_gait_markov_next(const lm_gait *g, lm_row state, lm_row *next)
{
    if (g == NULL || next == NULL) {
        return LM_E_NULL;
    }
    lm_err e = lm_gait_validate(g, NULL);
    if (e != LM_OK) {
        return e;
    }
    if (!lm_gait_is_markov(g, NULL)) {
        return LM_E_NOT_MARKOV;
    }
    /* In a Markov gait every state has one predecessor, hence (the transitions form one
     * closed walk with as many edges as states) also exactly one successor. */
    for (unsigned r = 0; r < g->rows; r++) {
        if (g->row[r] == state) {
            *next = g->row[(r + 1u) % g->rows];
            return LM_OK;
        }
    }
    return LM_E_NOT_A_ROW;
}

bool lm_gait_same_realization(const lm_gait *a, const lm_gait *b)
{
    if (a == NULL || b == NULL || a->legs != b->legs || a->rows != b->rows) {
        return false;
    }
    for (unsigned r = 0; r < a->rows; r++) {
        if (a->row[r] != b->row[r] ||
            (uint64_t)a->duration[r] * b->duration[0] != (uint64_t)b->duration[r] * a->duration[0]) {
            return false;
        }
    }
    return true;
}

bool lm_gait_is_regular(const lm_gait *g)
{
    LM_ASSERT(g != NULL);
    if (g == NULL || !is_valid(g)) {
        return false;
    }
    uint64_t tau0[LM_GAIT_MAX_LEGS];
    zero_durations(g, tau0);
    for (unsigned i = 1; i < g->legs; i++) {
        if (tau0[i] != tau0[0]) {
            return false;
        }
    }
    return true;
}

/* Try to pair the legs still unpaired (bit set in `free_legs`) into symmetric pairs. */
static bool pair_up(unsigned free_legs, bool ok[LM_GAIT_MAX_LEGS][LM_GAIT_MAX_LEGS],
                    uint8_t partner[LM_GAIT_MAX_LEGS])
{
    if (free_legs == 0u) {
        return true;
    }
    unsigned i = 0;
    while (((free_legs >> i) & 1u) == 0u) {
        i++;
    }
    for (unsigned j = i + 1u; j < LM_GAIT_MAX_LEGS; j++) {
        if (((free_legs >> j) & 1u) != 0u && ok[i][j]) {
            if (pair_up(free_legs & ~((1u << i) | (1u << j)), ok, partner)) {
                partner[i] = (uint8_t)(j + 1u);
                partner[j] = (uint8_t)(i + 1u);
                return true;
            }
        }
    }
    return false;
}

bool lm_gait_is_symmetric(const lm_gait *g, uint8_t partner[LM_GAIT_MAX_LEGS])
{
    LM_ASSERT(g != NULL);
    if (g == NULL || !is_valid(g) || (g->legs % 2u) != 0u) {
        return false;
    }
    uint64_t start[LM_GAIT_MAX_ROWS];
    uint64_t tau = row_starts(g, start);
    uint64_t tau0[LM_GAIT_MAX_LEGS];
    uint64_t down[LM_GAIT_MAX_LEGS];
    zero_durations(g, tau0);
    for (unsigned i = 0; i < g->legs; i++) {
        down[i] = start[touchdown_row(g, i)];
    }
    /* Definition 11: equal duty factors and a phase shift of exactly one half, i.e.
     * 2 * ((d_j - d_i) mod tau) == tau, decided in integers. */
    bool ok[LM_GAIT_MAX_LEGS][LM_GAIT_MAX_LEGS];
    for (unsigned i = 0; i < LM_GAIT_MAX_LEGS; i++) {
        for (unsigned j = 0; j < LM_GAIT_MAX_LEGS; j++) {
            ok[i][j] = false;
            if (i < g->legs && j < g->legs && i != j && tau0[i] == tau0[j]) {
                uint64_t shift = (down[j] + tau - down[i]) % tau;
                ok[i][j] = (2u * shift == tau);
            }
        }
    }
    uint8_t found[LM_GAIT_MAX_LEGS] = {0};
    if (!pair_up((1u << g->legs) - 1u, ok, found)) {
        return false;
    }
    if (partner != NULL) {
        for (unsigned i = 0; i < LM_GAIT_MAX_LEGS; i++) {
            partner[i] = found[i];
        }
    }
    return true;
}
