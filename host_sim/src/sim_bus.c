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

/* ---- the HAL (hal.h) ----------------------------------------------------------------- */

bool lm_hal_can_send(lm_hal_port *port, const lm_can_frame *frame)
{
    if (port == NULL || frame == NULL) {
        return false;
    }
    bool ok = port->bus->api->send(port->bus, port, frame);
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
    return port->bus->api->receive(port->bus, port, frame);
}

void lm_hal_assert_failed(const char *file, int line)
{
    /* A firmware precondition failed: that is a bug in the simulator's use of the firmware
     * or in the firmware; stop loudly rather than walk on with wrong state. */
    sim_fail(3, "firmware assertion failed at %s:%d", file, line);
}
