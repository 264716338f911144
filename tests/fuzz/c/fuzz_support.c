/* Shared harness support: see fuzz_support.h. */
#include "fuzz_support.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

bool fz_done(const fz_in *in)
{
    return in->n == 0u;
}

uint8_t fz_u8(fz_in *in)
{
    if (in->n == 0u) {
        return 0u;
    }
    uint8_t v = in->p[0];
    in->p++;
    in->n--;
    return v;
}

uint16_t fz_u16(fz_in *in)
{
    unsigned lo = fz_u8(in);
    unsigned hi = fz_u8(in);
    return (uint16_t)(lo | (hi << 8));
}

uint32_t fz_u32(fz_in *in)
{
    uint32_t lo = fz_u16(in);
    uint32_t hi = fz_u16(in);
    return lo | (hi << 16);
}

void fz_bytes(fz_in *in, uint8_t *out, size_t n)
{
    for (size_t i = 0; i < n; i++) {
        out[i] = fz_u8(in);
    }
}

void fz_fail(const char *file, int line, const char *what)
{
    fprintf(stderr, "\n*** invariant violated at %s:%d: %s\n", file, line, what);
    fflush(stderr);
    abort();
}

int fz_protocol_dlc(unsigned id)
{
    if (id == 0x010u) {
        return 8; /* CTRL_CMD */
    }
    if (id >= 0x080u && id <= 0x088u) {
        return 8; /* FAULT, nodes 0..8 */
    }
    if (id >= 0x180u && id <= 0x188u) {
        return 8; /* CTRL_STATUS (0x180), LEG_FB legs 1..8 */
    }
    if (id >= 0x201u && id <= 0x208u) {
        return 2; /* ACT_CMD legs 1..8 */
    }
    if (id >= 0x700u && id <= 0x708u) {
        return 4; /* HEARTBEAT, nodes 0..8 */
    }
    return -1;
}

/* ---- the HAL ---------------------------------------------------------------------------- */

struct lm_hal_port {
    lm_can_frame rx[FZ_RX_QUEUE];
    size_t rx_head;
    size_t rx_count;
    lm_can_frame sent[FZ_TX_LOG];
    size_t sent_count;
    lm_can_frame taken[FZ_RX_QUEUE];
    size_t taken_count;
    size_t refused;
    bool refuse;
};

static struct lm_hal_port ports[FZ_PORTS];

void fz_hal_reset(void)
{
    for (unsigned i = 0; i < FZ_PORTS; i++) {
        ports[i].rx_head = 0u;
        ports[i].rx_count = 0u;
        ports[i].sent_count = 0u;
        ports[i].taken_count = 0u;
        ports[i].refused = 0u;
        ports[i].refuse = false;
    }
}

lm_hal_port *fz_port(unsigned i)
{
    return i < FZ_PORTS ? &ports[i] : NULL;
}

bool fz_hal_inject(lm_hal_port *port, const lm_can_frame *f)
{
    if (port->rx_count == FZ_RX_QUEUE) {
        return false;
    }
    port->rx[(port->rx_head + port->rx_count) % FZ_RX_QUEUE] = *f;
    port->rx_count++;
    return true;
}

size_t fz_hal_pending(const lm_hal_port *port)
{
    return port->rx_count;
}

void fz_hal_set_refuse(lm_hal_port *port, bool refuse)
{
    port->refuse = refuse;
}

size_t fz_hal_sent_count(const lm_hal_port *port)
{
    return port->sent_count;
}

const lm_can_frame *fz_hal_sent(const lm_hal_port *port, size_t i)
{
    return i < port->sent_count ? &port->sent[i] : NULL;
}

size_t fz_hal_refused_count(const lm_hal_port *port)
{
    return port->refused;
}

size_t fz_hal_taken_count(const lm_hal_port *port)
{
    return port->taken_count;
}

const lm_can_frame *fz_hal_taken(const lm_hal_port *port, size_t i)
{
    return i < port->taken_count ? &port->taken[i] : NULL;
}

void fz_hal_clear_sent(lm_hal_port *port)
{
    port->sent_count = 0u;
    port->taken_count = 0u;
    port->refused = 0u;
}

bool lm_hal_can_send(lm_hal_port *port, const lm_can_frame *frame)
{
    FZ_CHECK(port != NULL && frame != NULL);
    FZ_CHECK(frame->id <= LM_CAN_ID_MAX && frame->dlc <= LM_CAN_DLC_MAX);
    if (port->refuse || port->sent_count == FZ_TX_LOG) {
        port->refused++;
        return false;
    }
    port->sent[port->sent_count++] = *frame;
    return true;
}

bool lm_hal_can_receive(lm_hal_port *port, lm_can_frame *frame)
{
    FZ_CHECK(port != NULL && frame != NULL);
    if (port->rx_count == 0u) {
        return false;
    }
    *frame = port->rx[port->rx_head];
    port->rx_head = (port->rx_head + 1u) % FZ_RX_QUEUE;
    port->rx_count--;
    if (port->taken_count < FZ_RX_QUEUE) {
        port->taken[port->taken_count++] = *frame;
    }
    return true;
}

/* The firmware's assert hook: a violated precondition is a bug the fuzzer must report. */
void lm_hal_assert_failed(const char *file, int line)
{
    fprintf(stderr, "\n*** firmware LM_ASSERT failed at %s:%d\n", file, line);
    fflush(stderr);
    abort();
}

bool fz_trace(void)
{
    static int trace = -1;
    if (trace < 0) {
        trace = getenv("FUZZ_TRACE") != NULL;
    }
    return trace != 0;
}

unsigned fz_env_limit(const char *name, unsigned max)
{
    const char *v = getenv(name);
    if (v == NULL) {
        return max;
    }
    char *end = NULL;
    unsigned long n = strtoul(v, &end, 10);
    if (v[0] < '0' || v[0] > '9' || end == v || *end != '\0' || n < 1u || n > max) {
        fprintf(stderr, "*** %s: '%s' is not a whole number from 1 to %u\n", name, v, max);
        exit(2);
    }
    return (unsigned)n;
}
