/**
 * @file sim_monitor.h
 * @brief The bus monitor: every frame on the bus, whoever sent it, is written to the candump
 *        log (--log), counted (frames, worst-case stuffed bits, before and after START) and
 *        decoded; it keeps what the frames say: the controller's CTRL_STATUS (state, stage,
 *        commanded legs, cycle count, "running"), the FAULT frames, which legs have sent
 *        LEG_FB, and the latest ACT_CMD to each leg (the commands the plant received, for the
 *        trace).  It is a listener only: it sends nothing and no node reads it.
 */
#ifndef HOST_SIM_MONITOR_H
#define HOST_SIM_MONITOR_H

#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>

#include "locomata/can_proto.h"
#include "locomata/gait.h"
#include "locomata/leg.h"
#include "sim_bus.h"
#include "sim_machine.h"

/** FAULT frames kept (all are counted). */
#define SIM_MAX_FAULTS 64

/** One FAULT frame. */
typedef struct {
    double t_s;
    uint8_t node;
    uint8_t code;
    uint8_t leg;
    uint16_t detail;
    bool walking; /**< raised after START (before it: e.g. legs that ran before the controller) */
} sim_fault_rec;

typedef struct {
    sim_bus *bus;
    FILE *log;                   /**< candump -l log, or NULL */
    uint64_t log_epoch_us;       /**< added to simulation time in the log's timestamps */
    int legs;                    /**< the machine's legs */
    lm_can_codec codec;          /**< the monitor's own decoder */
    /* counts */
    uint64_t frames, bits;                 /**< every frame */
    uint64_t frames_walking, bits_walking; /**< frames seen while walking (after START) */
    uint32_t rejects;                      /**< frames the codec refused */
    /* what the frames said */
    bool legs_seen[SIM_MAX_LEGS];          /**< LEG_FB received from leg i+1 */
    lm_leg_cmd act_cmd[SIM_MAX_LEGS];      /**< latest ACT_CMD to leg i+1 (locked before any) */
    uint32_t status_frames;                /**< CTRL_STATUS frames seen */
    uint8_t ctrl_state, stage;             /**< latest CTRL_STATUS */
    lm_row cmd_legs;
    uint16_t cycle_count;
    bool running;                          /**< a CTRL_STATUS said RUNNING */
    double running_since_s;
    sim_fault_rec faults[SIM_MAX_FAULTS];  /**< the first SIM_MAX_FAULTS FAULT frames */
    unsigned nfaults, faults_total, faults_walking;
} sim_monitor;

/** Listen on `bus`; `log` (may be NULL) gets every frame, timestamped log_epoch_us + time. */
void sim_monitor_init(sim_monitor *m, sim_bus *bus, int legs, FILE *log, uint64_t log_epoch_us);

/** Take every frame the bus has seen up to simulation time t_us; `walking`: after START. */
void sim_monitor_drain(sim_monitor *m, uint64_t t_us, bool walking);

/** Bus load: worst-case bits while walking over LM_CAN_BITRATE x walking time, 0..1. */
double sim_monitor_bus_load(const sim_monitor *m, double walking_s);

#endif /* HOST_SIM_MONITOR_H */
