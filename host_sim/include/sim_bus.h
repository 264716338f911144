/**
 * @file sim_bus.h
 * @brief The simulator's CAN bus: one interface, two backends chosen at run time (a
 *        function-pointer table in the style of Zephyr's `struct can_driver_api`).
 *
 *  - in-process (sim_bus_inproc_open): the default.  A frame sent by one port is appended to
 *    every other port's receive queue at once; nodes are stepped in a fixed order, so a run is
 *    deterministic and in lockstep with the physics.  Needs no kernel support.
 *  - SocketCAN (sim_bus_socketcan_open): one raw AF_CAN socket per port plus one monitor
 *    socket, so `candump IFACE` and other processes see every frame.  Only
 *    sim_bus_socketcan.c includes <linux/can.h>.
 *
 * Every frame on the bus (whoever sent it, this process or another) also reaches the monitor
 * (sim_bus_monitor), which the simulator uses for the candump log, the bus statistics and
 * what it shows on the progress line.  Ports are the firmware's lm_hal_port: the HAL
 * (sim_hal.c) forwards lm_hal_can_send/receive to the port's bus.
 */
#ifndef HOST_SIM_BUS_H
#define HOST_SIM_BUS_H

#include <stdbool.h>
#include <stdint.h>

#include "locomata/hal.h"

/** Most ports (nodes hosted by this process, plus the operator) on one bus. */
#define SIM_BUS_MAX_PORTS 12
/** Receive queue depth of an in-process port (a CAN controller's FIFO), frames. */
#define SIM_BUS_RX_DEPTH 64
/** Monitor queue depth, frames (drained every simulation step). */
#define SIM_BUS_MONITOR_DEPTH 1024

typedef struct sim_bus sim_bus;

/** A ring of frames. */
typedef struct {
    lm_can_frame f[SIM_BUS_MONITOR_DEPTH];
    unsigned head, count, cap;
} sim_frame_queue;

/** Delayed frames held at once (--inject delay), frames. */
#define SIM_BUS_DELAY_DEPTH 2048

/** Injected faults of one port (--inject, sim_inject.h); all zero on a healthy bus. */
typedef struct {
    bool silent;              /**< frames sent are lost (the sender is told they went) */
    bool busoff;              /**< sends refused, nothing received */
    uint32_t delay_us;        /**< frames sent reach the bus this much later */
} sim_port_fault;

/** A node's attachment to the bus: the firmware's opaque lm_hal_port. */
struct lm_hal_port {
    sim_bus *bus;
    int index;                /**< 0..SIM_BUS_MAX_PORTS-1 */
    const char *name;         /**< for messages: "controller", "leg 1", "operator" */
    int fd;                   /**< SocketCAN socket, -1 in-process */
    sim_frame_queue rx;       /**< in-process receive queue (cap SIM_BUS_RX_DEPTH) */
    uint32_t tx_frames, tx_dropped, rx_overruns;
    sim_port_fault fault;     /**< injected faults (zero: none) */
};

/** The backend's operations. */
typedef struct {
    const char *name;
    /** Set up `port` (already zeroed, index/name/bus set). @return 0 or -1 (errno-style message printed). */
    int (*attach)(sim_bus *bus, lm_hal_port *port);
    bool (*send)(sim_bus *bus, lm_hal_port *port, const lm_can_frame *f);
    bool (*receive)(sim_bus *bus, lm_hal_port *port, lm_can_frame *f);
    /** Next frame seen on the bus by the monitor tap. */
    bool (*monitor)(sim_bus *bus, lm_can_frame *f);
    void (*close)(sim_bus *bus);
} sim_bus_api;

struct sim_bus {
    const sim_bus_api *api;
    char iface[32];           /**< interface name written in the log */
    lm_hal_port port[SIM_BUS_MAX_PORTS];
    int ports;
    int monitor_fd;           /**< SocketCAN monitor socket */
    sim_frame_queue monitor_q;/**< in-process monitor queue */
    uint32_t monitor_overruns;
    /* injected bus faults (--inject; sim_inject.c sets them, the HAL below applies them) */
    uint64_t now_us;          /**< simulation time, set by sim_bus_tick */
    double drop_rate;         /**< probability that a frame put on the bus is lost */
    double garbage_rate;      /**< probability that a random frame follows a frame */
    uint64_t rng_drop, rng_garbage; /**< their generators (xorshift64*, seeded) */
    lm_hal_port *injector;    /**< the port garbage frames come from (NULL: none) */
    struct {
        uint64_t due_us;
        int port;
        lm_can_frame f;
    } delayed[SIM_BUS_DELAY_DEPTH];
    unsigned ndelayed;
    uint32_t inj_lost, inj_dropped, inj_garbage, inj_delayed, inj_delay_overflow;
};

/** Open the in-process bus; `iface` is only the name written in logs. */
int sim_bus_inproc_open(sim_bus *bus, const char *iface);

/**
 * Open SocketCAN interface `iface`.
 * @return 0; -1 after printing a clear message (no AF_CAN in this kernel, no such interface,
 *         interface down, permission).
 */
int sim_bus_socketcan_open(sim_bus *bus, const char *iface);

/** Create a port for a node.  @return the port or NULL (message printed). */
lm_hal_port *sim_bus_add_port(sim_bus *bus, const char *name);

/** Take the next frame the monitor saw. */
bool sim_bus_monitor(sim_bus *bus, lm_can_frame *f);

/** Seed the drop and garbage generators (from --seed). */
void sim_bus_seed(sim_bus *bus, uint64_t seed);

/** The simulation time is now now_us: delayed frames that are due go onto the bus. */
void sim_bus_tick(sim_bus *bus, uint64_t now_us);

/** Close the bus and its ports. */
void sim_bus_close(sim_bus *bus);

/** Queue helpers (used by the in-process backend). */
void sim_queue_init(sim_frame_queue *q, unsigned cap);
bool sim_queue_push(sim_frame_queue *q, const lm_can_frame *f);
bool sim_queue_pop(sim_frame_queue *q, lm_can_frame *f);


#endif /* HOST_SIM_BUS_H */
