/**
 * @file sim_nodes.h
 * @brief The CAN nodes this process hosts: the firmware's leg nodes (lm_legnode, one per leg
 *        of the machine) and its controller node (lm_ctrlnode), unmodified, each on its own
 *        bus port.  host_sim creates them, passes them the time and steps them; everything a
 *        node learns and commands goes over CAN.  The leg nodes' hardware is the model: a leg
 *        node reads its leg's sensors from it and its returned commands drive the joints.
 */
#ifndef HOST_SIM_NODES_H
#define HOST_SIM_NODES_H

#include <stdbool.h>
#include <stdint.h>

#include "locomata/ctrlnode.h"
#include "locomata/gait.h"
#include "locomata/hal.h"
#include "locomata/legnode.h"
#include "sim_bus.h"
#include "sim_machine.h"

typedef struct {
    int legs;                                /**< leg nodes hosted (0: none, --role controller) */
    lm_hal_port *leg_port[SIM_MAX_LEGS];
    char leg_port_name[SIM_MAX_LEGS][16];    /**< "leg 1", ... */
    lm_legnode leg[SIM_MAX_LEGS];
    bool have_ctrl;                          /**< the controller node is hosted */
    lm_hal_port *ctrl_port;
    lm_ctrlnode ctrl;
    /* --inject stuck (sim_inject.h): per leg, bit s (sim_signal) of stuck_mask set = signal s
     * reads bit s of stuck_value whatever the model senses; zero on a healthy machine */
    uint8_t stuck_mask[SIM_MAX_LEGS];
    uint8_t stuck_value[SIM_MAX_LEGS];
} sim_nodes;

/** Attach one port per leg (nodes 1..legs) to the bus.  @return 0, or -1 (message printed). */
int sim_nodes_attach_legs(sim_nodes *n, sim_bus *bus, int legs);

/** Attach the controller node's port.  @return 0, or -1 (message printed). */
int sim_nodes_attach_ctrl(sim_nodes *n, sim_bus *bus);

/** Boot the leg nodes at now_us.  @return 0, or -1 (message printed). */
int sim_nodes_boot_legs(sim_nodes *n, uint32_t now_us);

/**
 * Boot the controller node at now_us with the catalog gait `gait_id`; a gait that is not in
 * the firmware catalog (`custom` not NULL) is loaded as the node's custom gait
 * (lm_ctrlnode_init_gait: the table a board would carry in flash), selectable over CAN as
 * gait id LM_CTRLNODE_GAIT_CUSTOM.  It boots with the sync controller (every valid gait
 * accepts it) and no cycle time: the operator's SELECT chooses the gait, the controller and
 * the cycle time over CAN, as on the machine.
 * @return 0, or -1 (message printed)
 */
int sim_nodes_boot_ctrl(sim_nodes *n, uint32_t now_us, uint8_t gait_id, const lm_gait *custom,
                        uint8_t min_support_legs);

/**
 * Step every leg node at now_us: sensors from the model (with any stuck signal replaced by
 * its stuck value), lm_legnode_step(), the returned commands to the model's actuators.  cmd_out (legs entries, may be NULL) receives them.
 */
void sim_nodes_step_legs(sim_nodes *n, uint32_t now_us, lm_leg_cmd *cmd_out);

/** Step the controller node at now_us (lm_ctrlnode_step). */
void sim_nodes_step_ctrl(sim_nodes *n, uint32_t now_us);

#endif /* HOST_SIM_NODES_H */
