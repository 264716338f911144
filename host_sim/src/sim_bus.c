/* The bus interface, the in-process backend and the HAL binding (lm_hal_can_*). */
#include "sim_bus.h"
#include "sim_err.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

void sim_queue_init(sim_frame_queue *q, unsigned cap)
{
    q->head = 0;
    q->count = 0;
    q->cap = cap;
}

bool sim_queue_push(sim_frame_queue *q, const lm_can_frame *f)
{
    if (q->count >= q->cap) {
        return false;
    }
    q->f[(q->head + q->count) % q->cap] = *f;
    q->count++;
    return true;
}

bool sim_queue_pop(sim_frame_queue *q, lm_can_frame *f)
{
    if (q->count == 0) {
        return false;
    }
    *f = q->f[q->head];
    q->head = (q->head + 1u) % q->cap;
    q->count--;
    return true;
}

/* ---- in-process backend ------------------------------------------------------------ */

static int inproc_attach(sim_bus *bus, lm_hal_port *port)
{
    (void)bus;
    port->fd = -1;
    sim_queue_init(&port->rx, SIM_BUS_RX_DEPTH);
    return 0;
}

static bool inproc_send(sim_bus *bus, lm_hal_port *port, const lm_can_frame *f)
{
    if (f->id > LM_CAN_ID_MAX || f->dlc > LM_CAN_DLC_MAX) {
        return false;
    }
    /* Broadcast: every other attached controller receives it (a CAN controller does not
     * receive its own frames); a full FIFO loses the frame at that receiver only. */
    for (int i = 0; i < bus->ports; i++) {
        lm_hal_port *p = &bus->port[i];
        if (p != port && !sim_queue_push(&p->rx, f)) {
            p->rx_overruns++;
        }
    }
    if (!sim_queue_push(&bus->monitor_q, f)) {
        bus->monitor_overruns++;
    }
    return true;
}

static bool inproc_receive(sim_bus *bus, lm_hal_port *port, lm_can_frame *f)
{
    (void)bus;
    return sim_queue_pop(&port->rx, f);
}

static bool inproc_monitor(sim_bus *bus, lm_can_frame *f)
{
    return sim_queue_pop(&bus->monitor_q, f);
}

static void inproc_close(sim_bus *bus)
{
    (void)bus;
}

static const sim_bus_api inproc_api = {
    .name = "in-process",
    .attach = inproc_attach,
    .send = inproc_send,
    .receive = inproc_receive,
    .monitor = inproc_monitor,
    .close = inproc_close,
};

int sim_bus_inproc_open(sim_bus *bus, const char *iface)
{
    memset(bus, 0, sizeof *bus);
    bus->api = &inproc_api;
    bus->monitor_fd = -1;
    snprintf(bus->iface, sizeof bus->iface, "%s", iface);
    sim_queue_init(&bus->monitor_q, SIM_BUS_MONITOR_DEPTH);
    return 0;
}

/* ---- the interface ------------------------------------------------------------------- */

lm_hal_port *sim_bus_add_port(sim_bus *bus, const char *name)
{
    if (bus->ports >= SIM_BUS_MAX_PORTS) {
        sim_err("too many CAN ports (at most %d)", SIM_BUS_MAX_PORTS);
        return NULL;
    }
    lm_hal_port *p = &bus->port[bus->ports];
    memset(p, 0, sizeof *p);
    p->bus = bus;
    p->index = bus->ports;
    p->name = name;
    p->fd = -1;
    if (bus->api->attach(bus, p) != 0) {
        return NULL;
    }
    bus->ports++;
    return p;
}

bool sim_bus_monitor(sim_bus *bus, lm_can_frame *f)
{
    return bus->api->monitor(bus, f);
}

void sim_bus_close(sim_bus *bus)
{
    if (bus->api != NULL) {
        bus->api->close(bus);
    }
}

/* ---- injected faults (sim_inject.h) ---------------------------------------------------- */

/* xorshift64* (Vigna): a small seeded generator, so a run with --inject repeats exactly. */
static uint64_t rng_next(uint64_t *s)
{
    uint64_t x = *s;
    x ^= x >> 12;
    x ^= x << 25;
    x ^= x >> 27;
    *s = x;
    return x * 0x2545F4914F6CDD1DULL;
}

/* uniform in [0, 1) */
static double rng_unit(uint64_t *s)
{
    return (double)(rng_next(s) >> 11) * (1.0 / 9007199254740992.0);
}

static uint64_t seed_mix(uint64_t seed, uint64_t k)
{
    uint64_t z = seed + 0x9E3779B97F4A7C15ULL * (k + 1u);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    z ^= z >> 31;
    return z != 0 ? z : 0x853C49E6748FEA9BULL;
}

void sim_bus_seed(sim_bus *bus, uint64_t seed)
{
    bus->rng_drop = seed_mix(seed, 1);
    bus->rng_garbage = seed_mix(seed, 2);
}

/* Put a frame on the bus: the backend delivers it, unless an injected drop loses it; an
 * injected garbage frame may follow it. */
static bool bus_put(sim_bus *bus, lm_hal_port *port, const lm_can_frame *f)
{
    if (bus->drop_rate > 0.0 && rng_unit(&bus->rng_drop) < bus->drop_rate) {
        bus->inj_dropped++;
        return true; /* lost on the wire: the sender does not know */
    }
    bool ok = bus->api->send(bus, port, f);
    if (ok && bus->garbage_rate > 0.0 && bus->injector != NULL &&
        rng_unit(&bus->rng_garbage) < bus->garbage_rate) {
        lm_can_frame g;
        memset(&g, 0, sizeof g);
        uint64_t r = rng_next(&bus->rng_garbage);
        g.id = (uint16_t)(r & 0x7FFu);
        g.dlc = (uint8_t)((r >> 11) % (LM_CAN_DLC_MAX + 1u));
        uint64_t d = rng_next(&bus->rng_garbage);
        for (unsigned i = 0; i < LM_CAN_DLC_MAX; i++) {
            g.data[i] = i < g.dlc ? (uint8_t)(d >> (8u * i)) : 0u;
        }
        if (bus->api->send(bus, bus->injector, &g)) {
            bus->inj_garbage++;
        }
    }
    return ok;
}

void sim_bus_tick(sim_bus *bus, uint64_t now_us)
{
    bus->now_us = now_us;
    if (bus->ndelayed == 0) {
        return;
    }
    /* release the frames that are due, in the order they were sent */
    unsigned keep = 0;
    for (unsigned i = 0; i < bus->ndelayed; i++) {
        if (bus->delayed[i].due_us <= now_us) {
            (void)bus_put(bus, &bus->port[bus->delayed[i].port], &bus->delayed[i].f);
        } else {
            bus->delayed[keep++] = bus->delayed[i];
        }
    }
    bus->ndelayed = keep;
}

/* ---- the HAL (hal.h) ----------------------------------------------------------------- */

bool lm_hal_can_send(lm_hal_port *port, const lm_can_frame *frame)
{
    if (port == NULL || frame == NULL) {
        return false;
    }
    sim_bus *bus = port->bus;
    if (port->fault.busoff) {
        port->tx_dropped++;
        return false; /* a bus-off controller refuses to send */
    }
    if (port->fault.silent) {
        port->tx_frames++;
        bus->inj_lost++;
        return true; /* a dead transmitter: the node believes the frame went */
    }
    if (port->fault.delay_us > 0) {
        if (bus->ndelayed >= SIM_BUS_DELAY_DEPTH) {
            bus->inj_delay_overflow++;
            return true;
        }
        bus->delayed[bus->ndelayed].due_us = bus->now_us + port->fault.delay_us;
        bus->delayed[bus->ndelayed].port = port->index;
        bus->delayed[bus->ndelayed].f = *frame;
        bus->ndelayed++;
        bus->inj_delayed++;
        port->tx_frames++;
        return true;
    }
    bool ok = bus_put(bus, port, frame);
    if (ok) {
        port->tx_frames++;
    } else {
        port->tx_dropped++;
    }
    return ok;
}

bool lm_hal_can_receive(lm_hal_port *port, lm_can_frame *frame)
{
    if (port == NULL || frame == NULL) {
        return false;
    }
    if (port->fault.busoff) {
        /* bus-off: nothing is received; what reached the queue is lost */
        while (port->bus->api->receive(port->bus, port, frame)) {
        }
        return false;
    }
    return port->bus->api->receive(port->bus, port, frame);
}

void lm_hal_assert_failed(const char *file, int line)
{
    /* A firmware precondition failed: that is a bug in the simulator's use of the firmware
     * or in the firmware; stop loudly rather than walk on with wrong state. */
    sim_fail(3, "firmware assertion failed at %s:%d", file, line);
}
