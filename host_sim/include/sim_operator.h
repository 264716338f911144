/**
 * @file sim_operator.h
 * @brief The operator: the person at the machine's console, as a script of CTRL_CMD frames
 *        sent on its own bus port.
 *
 *   - SELECT (gait id, controller, cycle time) at SIM_OP_SELECT_US;
 *   - START once the machine has stood for the settle time and every leg has been heard from
 *     (LEG_FB seen by the bus monitor);
 *   - before START, a controller in its safe state (e.g. it saw legs that had been holding
 *     because the plant ran before it) is sent CLEAR_FAULT, at most SIM_OP_CLEAR_MAX times and
 *     at most every SIM_OP_CLEAR_EVERY_US, then SELECT again: the only way out of the safe
 *     state, as on the real machine;
 *   - with --schedule, after START: at each later entry's T (or at START, if T came before
 *     it), SET_CYCLE TAU for a change of cycle time alone, SELECT (gait, controller, TAU) for
 *     a change of gait (sim_schedule.h).
 *
 * It knows the controller only from the frames on the bus (the monitor's view).
 */
#ifndef HOST_SIM_OPERATOR_H
#define HOST_SIM_OPERATOR_H

#include <stdbool.h>
#include <stdint.h>

#include "locomata/controller.h"
#include "locomata/hal.h"
#include "sim_monitor.h"
#include "sim_schedule.h"

/** SELECT is sent at this simulation time, us. */
#define SIM_OP_SELECT_US 100000u
/** CLEAR_FAULT: at most this many ... */
#define SIM_OP_CLEAR_MAX 5u
/** ... at most this often, us. */
#define SIM_OP_CLEAR_EVERY_US 200000u

typedef struct {
    lm_hal_port *port;
    uint8_t gait_id;
    lm_ctrl_kind controller;
    uint16_t cycle_time_ms;
    uint64_t settle_us;          /**< START not before this */
    bool select_sent;
    bool start_sent;
    uint64_t start_us;           /**< when START was sent */
    uint64_t last_clear_us;
    unsigned clear_faults_sent;
    uint32_t status_at_clear;    /**< monitor's CTRL_STATUS count when CLEAR_FAULT was sent */
    const sim_schedule *schedule; /**< --schedule, or NULL */
    int sched_next;              /**< the next entry to send (1..n) */
    uint64_t sched_sent_us[SIM_SCHED_MAX]; /**< when entry k's frame was sent */
} sim_operator;

void sim_operator_init(sim_operator *op, lm_hal_port *port, uint8_t gait_id,
                       lm_ctrl_kind controller, double cycle_s, double settle_s);

/** Follow `s` (may be NULL) after START: sim_operator_init first. */
void sim_operator_schedule(sim_operator *op, const sim_schedule *s);

/**
 * Send what the script says at simulation time t_us, given what the monitor has seen.
 * @return 0, or -1 when a frame could not be sent (message printed)
 */
int sim_operator_step(sim_operator *op, uint64_t t_us, const sim_monitor *mon);

#endif /* HOST_SIM_OPERATOR_H */
