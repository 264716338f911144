/**
 * @file sim_ctrl.h
 * @brief The controller node as the simulator hosts it: the firmware's application (ctrlnode.h,
 *        lm_ctrlnode_*) bound to one bus port.  The simulator creates it, passes it the time and
 *        steps it; everything it learns and commands goes over CAN (the operator's CTRL_CMD
 *        frames select the gait and controller and start it).
 */
#ifndef HOST_SIM_CTRL_H
#define HOST_SIM_CTRL_H

#include <stdint.h>

#include "locomata/ctrlnode.h"
#include "locomata/gait.h"
#include "locomata/hal.h"

/**
 * Boot the controller node on `port` at now_us.  A gait that is not in the firmware catalog
 * (`custom` not NULL) is loaded as the node's custom gait (lm_ctrlnode_init_gait: the table a
 * board would carry in flash), selectable over CAN as gait id LM_CTRLNODE_GAIT_CUSTOM.
 * @return 0, or -1 with a message on stderr
 */
int sim_ctrl_init(lm_hal_port *port, uint32_t now_us, uint8_t gait_id, const lm_gait *custom,
                  lm_ctrl_kind kind);

/** One controller step at now_us (lm_ctrlnode_step). */
void sim_ctrl_step(uint32_t now_us);

/** The node, for counters in the summary. */
const lm_ctrlnode *sim_ctrl_app(void);

#endif /* HOST_SIM_CTRL_H */
