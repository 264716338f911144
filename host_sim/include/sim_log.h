/**
 * @file sim_log.h
 * @brief candump -l format log: one line per frame, `(SECONDS.MICROS) IFACE ID#HEX`, the
 *        timestamp being the log epoch (--log-epoch, default 1700000000 s) plus simulation
 *        time (seconds zero-padded to 10 digits, as candump prints them), the id as three
 *        upper-case hex digits, the data as upper-case hex bytes without separators.
 *        canplayer, log2asc and python-can's LogReader read it.
 */
#ifndef HOST_SIM_LOG_H
#define HOST_SIM_LOG_H

#include <stdint.h>
#include <stdio.h>

#include "locomata/hal.h"
#include "sim_out.h"

/** Format one frame at time t_us (epoch included) as a candump -l line (with '\n') into buf
 *  (>= 64 bytes). @return length. */
int sim_log_format(char *buf, size_t size, uint64_t t_us, const char *iface, const lm_can_frame *f);

/** Write one frame to a log file.  @return 0, or -1 when the write failed (errno set). */
int sim_log_write(sim_out *out, uint64_t t_us, const char *iface, const lm_can_frame *f);

#endif /* HOST_SIM_LOG_H */
