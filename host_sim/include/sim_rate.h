/**
 * @file sim_rate.h
 * @brief --hip-rate-profile: the common support-phase hip rate r(t), a multiplier of every
 *        leg's support (REARWARD) hip speed over simulation time (docs/simulator.md, "Rate
 *        profiles").  Time t is the simulation clock, the clock of the log and of --inject.
 *
 * Forms (SPEC):
 *   steps:T=S[,T=S...]        piecewise constant: r = S from T (seconds) until the next T;
 *                             the first T is 0, the Ts strictly increase
 *   sine:mean=M,amp=A,period=P[,phase=F]
 *                             r = M + A sin(2 pi (t / P + F)); A >= 0, P > 0 s, F in 0..1
 *                             cycles; M - A and M + A within SIM_RATE_MIN..SIM_RATE_MAX
 *   walk:lo=L,hi=H,sigma=S,dt=D[,start=X][,seed=N]
 *                             a seeded random walk: points r_k at t = k D, r_0 = X (default
 *                             (L + H) / 2), each r_(k+1) = r_k plus a normal(0, S) draw,
 *                             reflected into [L, H]; r(t) is linear between the points (a
 *                             continuous rate); the draws come from the walk's own generator
 *                             (splitmix64 + Box-Muller), seeded by N (default --seed): same
 *                             SPEC and seed, same r(t)
 * Every rate (S, M +- A, L, H, X) lies in SIM_RATE_MIN..SIM_RATE_MAX.
 */
#ifndef HOST_SIM_RATE_H
#define HOST_SIM_RATE_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

/** The range of every rate a profile gives (that of --hip-speed-scale). */
#define SIM_RATE_MIN 0.05
#define SIM_RATE_MAX 20.0
/** The most points of a steps: profile. */
#define SIM_RATE_MAX_STEPS 64
/** The latest T of a steps: profile and the longest sine period, s (--inject's range). */
#define SIM_RATE_MAX_T_S 3600.0
/** The shortest walk interval dt, s. */
#define SIM_RATE_MIN_DT_S 0.001

typedef enum { SIM_RATE_NONE = 0, SIM_RATE_STEPS, SIM_RATE_SINE, SIM_RATE_WALK } sim_rate_kind;

/** A parsed profile and, for walk:, the walk's state (advanced by sim_rate_at). */
typedef struct {
    sim_rate_kind kind;
    const char *spec;                   /**< as given (NULL: none) */
    int nsteps;                         /**< steps: */
    double step_t[SIM_RATE_MAX_STEPS], step_r[SIM_RATE_MAX_STEPS];
    double mean, amp, period, phase;    /**< sine: */
    double lo, hi, sigma, dt, start;    /**< walk: */
    uint64_t seed;                      /**< walk: seed= or --seed */
    /* walk state */
    uint64_t rng;
    uint64_t k;                         /**< the interval [k dt, (k+1) dt) r is in */
    double r, r_next;                   /**< the walk's points r_k and r_(k+1) */
} sim_rate;

/**
 * Parse SPEC (kept by pointer) for a run whose --seed is @p default_seed.
 * @return 0, or -1 with a message naming the field and its value in err.
 */
int sim_rate_parse(const char *spec, unsigned long default_seed, sim_rate *out, char *err,
                   size_t size);

/** Back to t = 0 (walk: the first value and a fresh generator). */
void sim_rate_reset(sim_rate *p);

/** r(t), t in simulation seconds; for walk: t must not decrease between resets. kind NONE: 1. */
double sim_rate_at(sim_rate *p, double t_s);

#endif /* HOST_SIM_RATE_H */
