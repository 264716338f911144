/* The controller node: the firmware's lm_ctrlnode, unmodified, on a simulator bus port. */
#include "sim_ctrl.h"

#include <stdio.h>
#include <string.h>

static lm_ctrlnode cn;

int sim_ctrl_init(lm_hal_port *port, uint32_t now_us, uint8_t gait_id, const lm_gait *custom,
                  lm_ctrl_kind kind)
{
    lm_ctrlnode_config cfg;
    memset(&cfg, 0, sizeof cfg);
    cfg.port = port;
    /* boot with the sync controller (every valid gait accepts it); the operator's SELECT
     * then chooses the gait, the controller and the cycle time over CAN */
    cfg.controller = LM_CTRL_SYNC;
    cfg.gait_id = custom != NULL ? 0 : gait_id;
    cfg.cycle_time_ms = 0;
    (void)kind;
    lm_err e = custom != NULL ? lm_ctrlnode_init_gait(&cn, &cfg, custom, now_us)
                              : lm_ctrlnode_init(&cn, &cfg, now_us);
    if (e != LM_OK) {
        fprintf(stderr, "host_sim: the controller node refused to boot: %s (%d)\n",
                lm_err_name(e), (int)e);
        return -1;
    }
    return 0;
}

void sim_ctrl_step(uint32_t now_us)
{
    lm_ctrlnode_step(&cn, now_us);
}

const lm_ctrlnode *sim_ctrl_app(void)
{
    return &cn;
}
