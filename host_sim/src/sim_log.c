#include "sim_log.h"

#include <inttypes.h>

int sim_log_format(char *buf, size_t size, uint64_t t_us, const char *iface, const lm_can_frame *f)
{
    static const char hex[] = "0123456789ABCDEF";
    char data[2 * LM_CAN_DLC_MAX + 1];
    unsigned n = f->dlc > LM_CAN_DLC_MAX ? LM_CAN_DLC_MAX : f->dlc;
    for (unsigned i = 0; i < n; i++) {
        data[2 * i] = hex[f->data[i] >> 4];
        data[2 * i + 1] = hex[f->data[i] & 0x0Fu];
    }
    data[2 * n] = '\0';
    return snprintf(buf, size, "(%010" PRIu64 ".%06" PRIu64 ") %s %03X#%s\n", t_us / 1000000u,
                    t_us % 1000000u, iface, (unsigned)f->id, data);
}

int sim_log_write(sim_out *out, uint64_t t_us, const char *iface, const lm_can_frame *f)
{
    char line[96];
    int n = sim_log_format(line, sizeof line, t_us, iface, f);
    if (n <= 0 || (size_t)n >= sizeof line) {
        return -1;
    }
    return sim_out_line(out, line, (size_t)n);
}
