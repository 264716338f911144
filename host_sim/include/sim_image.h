/**
 * @file sim_image.h
 * @brief --controller-image: the controller node as an STM32F042 image on the emulated MCU
 *        (emu_mcu.h), attached to the controller's port of the simulated bus in lockstep with
 *        host_sim's ticks (docs/simulator.md "The controller image on the simulated machine").
 *
 * The timing (issue 16 contract, "The image's timing"): S is when the image enables SysTick;
 * host tick k (t = k P) is the image's step at E_k = S + 1 ms + k P.  The frames host tick k
 * has for the controller enter the wire at D_k = E_k - G (G = SIM_IMAGE_GUARD_US before the
 * SysTick), then the emulator runs to D_{k+1}: every frame the node puts on the wire in
 * [D_k, D_{k+1}) goes onto the bus in host tick k, where the host-built node's frames go.  A
 * step still running at D_{k+1} is an overrun (counted; its frames fall in the next tick).
 */
#ifndef HOST_SIM_IMAGE_H
#define HOST_SIM_IMAGE_H

#include <stdbool.h>
#include <stdint.h>

#include "emu_mcu.h"
#include "sim_bus.h"
#include "sim_report.h"

/** The default guard (--image-guard) before the SysTick at which a tick's frames enter the wire, us. */
#define SIM_IMAGE_GUARD_US 200u
/** The longest the image may take from reset to enabling SysTick (emulated), ms. */
#define SIM_IMAGE_BOOT_MAX_MS 500u

typedef struct {
    emu_mcu *mcu;
    const char *path;
    lm_hal_port *port;        /**< the controller's port */
    uint32_t period_us;       /**< step_period_us (the control period) */
    uint32_t guard_us;        /**< G: a tick's frames enter the wire at D_k = E_k - G (--image-guard) */
    uint8_t config[16];       /**< the configuration page written before reset */
    /** The port's status structs in the image's RAM, looked up once at open: [0]
     *  lm_stm32f0_status, [1] lm_stm32f0_can (size 0: the image has no such symbol) */
    struct {
        uint32_t addr, size;
    } status[2];
    bool locked;              /**< E_0 is known (SysTick enabled) */
    uint64_t e0_ns;           /**< E_0 */
    uint64_t ek_ns;           /**< E_k of the tick being run */
    uint32_t overruns;
    int64_t tx_after_min_ns, tx_after_max_ns; /**< a frame's leaving - E_k */
    uint64_t tx_frames, tx_refused;
    uint32_t wire_lost;       /**< frames the wire queue could not hold */
    double cpu_s;             /**< CPU time spent in the emulator */
} sim_image;

/** The configuration page's 16 bytes (issue 16 contract; crc32 as zlib.crc32). */
void sim_image_config_page(uint8_t out[16], uint8_t gait_id, uint8_t min_support_legs,
                           uint32_t step_period_us);

/**
 * Load the image for the controller's port (errors name the file; message printed).
 * @return 0 or -1
 */
int sim_image_open(sim_image *im, const char *path, lm_hal_port *port, uint8_t gait_id,
                   uint8_t min_support_legs, uint32_t period_us, uint32_t guard_us,
                   bool hse_absent);

/** Host tick k (the caller's step 2): the tick's frames onto the wire, the emulator to
 *  D_{k+1}.  @return 0, or -1 after an emulation error (message printed). */
int sim_image_tick(sim_image *im, uint64_t k);

/**
 * The node's cycle time after its latest step (the port's lm_stm32f0_status.cycle_us), us:
 * what --schedule follows, as lm_ctrlnode.cycle_us of the host-built node.
 * @return false when the image has no such word (another port, or an older status layout)
 */
bool sim_image_cycle_us(const sim_image *im, uint32_t *cycle_us);

/** The image section of the summary. */
void sim_image_results_get(const sim_image *im, sim_image_results *r);

void sim_image_close(sim_image *im);

#endif /* HOST_SIM_IMAGE_H */
