/* The hosted nodes: the firmware's leg nodes and controller node, each on a bus port. */
#include "sim_nodes.h"

#include <stdio.h>
#include <string.h>

#include "sim_err.h"
#include "sim_model.h"

int sim_nodes_attach_legs(sim_nodes *n, sim_bus *bus, int legs)
{
    n->legs = legs;
    for (int i = 0; i < legs; i++) {
        snprintf(n->leg_port_name[i], sizeof n->leg_port_name[i], "leg %d", i + 1);
        n->leg_port[i] = sim_bus_add_port(bus, n->leg_port_name[i]);
        if (n->leg_port[i] == NULL) {
            return -1;
        }
    }
    return 0;
}

int sim_nodes_attach_ctrl(sim_nodes *n, sim_bus *bus)
{
    n->ctrl_port = sim_bus_add_port(bus, "controller");
    n->have_ctrl = n->ctrl_port != NULL;
    return n->have_ctrl ? 0 : -1;
}

int sim_nodes_boot_legs(sim_nodes *n, uint32_t now_us)
{
    for (int i = 0; i < n->legs; i++) {
        lm_err e = lm_legnode_init(&n->leg[i], n->leg_port[i], (uint8_t)(i + 1), now_us);
        if (e != LM_OK) {
            sim_err("leg node %d refused to boot: %s (%d)", i + 1, lm_err_name(e), (int)e);
            return -1;
        }
    }
    return 0;
}

int sim_nodes_boot_ctrl(sim_nodes *n, uint32_t now_us, uint8_t gait_id, const lm_gait *custom,
                        uint8_t min_support_legs)
{
    lm_ctrlnode_config cfg;
    memset(&cfg, 0, sizeof cfg);
    cfg.port = n->ctrl_port;
    cfg.controller = LM_CTRL_SYNC;
    cfg.gait_id = custom != NULL ? 0 : gait_id;
    cfg.cycle_time_ms = 0;
    cfg.min_support_legs = min_support_legs;
    lm_err e = custom != NULL ? lm_ctrlnode_init_gait(&n->ctrl, &cfg, custom, now_us)
                              : lm_ctrlnode_init(&n->ctrl, &cfg, now_us);
    if (e != LM_OK) {
        sim_err("the controller node refused to boot: %s (%d)", lm_err_name(e), (int)e);
        return -1;
    }
    return 0;
}

/* A stuck switch or a broken wire: the firmware reads the stuck value (bit order: h1 h2 h3
 * contact knee_raised knee_lowered, sim_inject.h's sim_signal). */
static void stick(lm_leg_feedback *fb, uint8_t mask, uint8_t value)
{
    bool *sig[6] = {&fb->h1, &fb->h2, &fb->h3, &fb->contact, &fb->knee_raised, &fb->knee_lowered};
    for (unsigned s = 0; s < 6u; s++) {
        if ((mask >> s) & 1u) {
            *sig[s] = ((value >> s) & 1u) != 0u;
        }
    }
}

void sim_nodes_step_legs(sim_nodes *n, uint32_t now_us, lm_leg_cmd *cmd_out)
{
    for (int i = 0; i < n->legs; i++) {
        lm_leg_feedback fb;
        lm_leg_cmd cmd;
        sim_model_sense(i, &fb);
        if (n->stuck_mask[i] != 0) {
            stick(&fb, n->stuck_mask[i], n->stuck_value[i]);
        }
        lm_legnode_step(&n->leg[i], now_us, &fb, &cmd);
        sim_model_set_cmd(i, cmd);
        if (cmd_out != NULL) {
            cmd_out[i] = cmd;
        }
    }
}

void sim_nodes_step_ctrl(sim_nodes *n, uint32_t now_us)
{
    lm_ctrlnode_step(&n->ctrl, now_us);
}
