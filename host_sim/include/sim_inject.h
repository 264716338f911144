/**
 * @file sim_inject.h
 * @brief Fault injection (--inject SPEC, repeatable): faults a real machine has, put into the
 *        simulation where they would happen, so that the firmware meets them as it would on
 *        the machine.  Nothing here touches a node's internals:
 *
 *   - sensors (stuck): the leg's sensed inputs are changed after the model senses them and
 *     before the leg node's firmware reads them, so the leg node reports the stuck value on
 *     the bus as it would a stuck switch or a broken wire;
 *   - the bus (silent, busoff, drop, garbage, delay): in the HAL (sim_bus.c), per port or for
 *     the whole bus;
 *   - the actuators (slow, jam): in the model (sim_model.c).
 *
 * Grammar (docs/simulator.md, "Fault injection"; host_sim --help):
 * @verbatim
 *   SPEC  := KIND ':' PARAM (',' PARAM)* '@' WHEN
 *   WHEN  := T | T1 '..' T2          simulation time, s (0..3600; T1 < T2); active from T
 *                                    (to the end of the run), or from T1 until T2
 *   stuck:leg=N,signal=S,value=0|1   S: h1 h2 h3 contact knee_raised knee_lowered
 *   silent:node=legN|controller      the node's frames are lost (it does not know)
 *   busoff:node=legN|controller      the node is bus-off: it can neither send nor receive
 *   drop:rate=R                      each frame is lost with probability R (0..1)
 *   garbage:rate=R                   after each frame a random frame follows with
 *                                    probability R (0..1): random id, length and data
 *   delay:node=legN|controller,ms=M  the node's frames arrive M ms late (1..1000)
 *   slow:leg=N,joint=hip|knee,scale=S  the joint's speeds times S (0.01..1)
 *   jam:leg=N,joint=hip|knee         the joint stops where it is, whatever it is commanded
 * @endverbatim
 * Random draws (drop, garbage) come from generators seeded from --seed and the injection's
 * place on the command line: same arguments + seed = same log.
 */
#ifndef HOST_SIM_INJECT_H
#define HOST_SIM_INJECT_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "sim_bus.h"
#include "sim_machine.h"
#include "sim_nodes.h"

/** Most --inject options. */
#define SIM_MAX_INJECT 16
/** Latest injection time, s. */
#define SIM_INJECT_MAX_T_S 3600.0
/** Longest --inject delay, ms. */
#define SIM_INJECT_MAX_DELAY_MS 1000.0

typedef enum {
    SIM_INJ_STUCK = 0,
    SIM_INJ_SILENT = 1,
    SIM_INJ_BUSOFF = 2,
    SIM_INJ_DROP = 3,
    SIM_INJ_GARBAGE = 4,
    SIM_INJ_DELAY = 5,
    SIM_INJ_SLOW = 6,
    SIM_INJ_JAM = 7
} sim_inj_kind;

/** Sensed signals a stuck injection can hold (bit numbers of sim_nodes' stuck masks). */
typedef enum {
    SIM_SIG_H1 = 0,
    SIM_SIG_H2 = 1,
    SIM_SIG_H3 = 2,
    SIM_SIG_CONTACT = 3,
    SIM_SIG_KNEE_RAISED = 4,
    SIM_SIG_KNEE_LOWERED = 5,
    SIM_SIG_COUNT = 6
} sim_signal;

/** One --inject. */
typedef struct {
    const char *spec;     /**< as given */
    sim_inj_kind kind;
    int leg;              /**< stuck, slow, jam: 1..legs */
    int node;             /**< silent, busoff, delay: 0 = controller, 1..legs = leg node */
    sim_signal signal;    /**< stuck */
    int value;            /**< stuck: 0 or 1 */
    double rate;          /**< drop, garbage */
    double ms;            /**< delay */
    int joint;            /**< slow, jam: 0 hip, 1 knee */
    double scale;         /**< slow */
    uint64_t t0_us;       /**< active from */
    uint64_t t1_us;       /**< until (UINT64_MAX: the end of the run) */
    bool has_end;
} sim_injection;

/**
 * Parse one SPEC for a machine of `legs` legs.  @return 0, or -1 with err naming the bad part
 * (the caller prints it and exits 2).
 */
int sim_inject_parse(const char *spec, int legs, sim_injection *out, char *err, size_t size);

/** Name of a signal ("h1", ...). */
const char *sim_signal_name(sim_signal s);

/** The active injections' state at simulation time t_us, applied to the nodes' sensors, the
 *  bus ports and the model.  Call once per step, before the nodes step, only when n > 0. */
void sim_inject_apply(const sim_injection *inj, int n, uint64_t t_us, sim_nodes *nodes,
                      sim_bus *bus, int legs, bool have_plant);

#endif /* HOST_SIM_INJECT_H */
