/* --trace: the model's state and the bus's commands, one CSV row per step. */
#include "sim_trace.h"

#include "sim_metrics.h"

void sim_trace_header(FILE *fp, int legs)
{
    fputs("t_s,com_x,com_y,torso_z,contacts", fp);
    for (int i = 1; i <= legs; i++) {
        fprintf(fp, ",hip%d_rad,knee%d_rad,cmd%d", i, i, i);
    }
    fputs(",margin_m,stage", fp);
    for (int i = 1; i <= legs; i++) {
        fprintf(fp, ",f%d_n", i);
    }
    fputs(",torso_up_z\n", fp);
}

void sim_trace_row(FILE *fp, double t_s, const sim_model_obs *obs, const lm_leg_cmd *act_cmd,
                   unsigned stage)
{
    fprintf(fp, "%.3f,%.4f,%.4f,%.4f,", t_s, obs->com[0], obs->com[1], obs->torso_pos[2]);
    for (int i = 0; i < obs->legs; i++) {
        fputc(obs->contact[i] ? '1' : '0', fp);
    }
    for (int i = 0; i < obs->legs; i++) {
        fprintf(fp, ",%.3f,%.3f,%d%d", obs->hip_rad[i], obs->knee_rad[i], (int)act_cmd[i].hip,
                (int)act_cmd[i].knee);
    }
    fprintf(fp, ",%.4f,%u", sim_stability_margin(obs), stage);
    for (int i = 0; i < obs->legs; i++) {
        fprintf(fp, ",%.1f", obs->foot_force_n[i]);
    }
    fprintf(fp, ",%.4f\n", obs->torso_up_z);
}
