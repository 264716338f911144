/**
 * @file fuzz_support.h
 * @brief What the libFuzzer harnesses of tests/fuzz/c/ share (docs/fuzzing.md): a reader that
 *        turns the fuzzer's bytes into numbers (0 once the input is used up, so every input
 *        is a complete, deterministic run), the check macro, and a minimal HAL (hal.h) with
 *        one port whose assert hook aborts.
 *
 * The HAL here replaces tests/support/hal_fake.c for fuzzing: the fake records asserts for
 * tests to inspect (the fuzzers must die on one), and clears about 1 MB per reset (too slow
 * for hundreds of thousands of runs a second).
 */
#ifndef LOCOMATA_FUZZ_SUPPORT_H
#define LOCOMATA_FUZZ_SUPPORT_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "locomata/hal.h"

/** The fuzzer's input, consumed from the front. */
typedef struct {
    const uint8_t *p;
    size_t n;
} fz_in;

/** True when every byte has been read. */
bool fz_done(const fz_in *in);
/** The next byte, 0 when none is left. */
uint8_t fz_u8(fz_in *in);
/** The next two bytes, little endian (missing bytes read 0). */
uint16_t fz_u16(fz_in *in);
/** The next four bytes, little endian (missing bytes read 0). */
uint32_t fz_u32(fz_in *in);
/** Fill n bytes (missing bytes read 0). */
void fz_bytes(fz_in *in, uint8_t *out, size_t n);

/** A violated invariant: print where and what, then abort() (libFuzzer saves the input). */
void fz_fail(const char *file, int line, const char *what) __attribute__((noreturn));

/** Check an invariant of the code under test. */
#define FZ_CHECK(cond) \
    do { \
        if (!(cond)) { \
            fz_fail(__FILE__, __LINE__, #cond); \
        } \
    } while (0)

/** The limit set by environment variable `name` (a whole number 1..max), else max; any other
 *  value is an error: the harness says so and exits 2 (a mistyped limit never runs silently). */
unsigned fz_env_limit(const char *name, unsigned max);

/** Whether FUZZ_TRACE is set in the environment (read once): the node harnesses then print
 *  how each run ended. */
bool fz_trace(void);

/* ---- the HAL: one port per node under test -------------------------------------------- */

/** Frames a port can have waiting to be received (more are dropped, as by a full FIFO). */
#define FZ_RX_QUEUE 64u
/** Frames a port records as sent between two fz_hal_clear_sent() calls (more are refused). */
#define FZ_TX_LOG 64u

/** Ports: 0 the node under test, 1 a spare. */
#define FZ_PORTS 2u

/** Forget every frame and flag of every port. */
void fz_hal_reset(void);
/** Port i (i < FZ_PORTS). */
lm_hal_port *fz_port(unsigned i);
/** Queue a frame for the port to receive; false (dropped) when its queue is full. */
bool fz_hal_inject(lm_hal_port *port, const lm_can_frame *f);
/** Frames waiting at the port. */
size_t fz_hal_pending(const lm_hal_port *port);
/** Make every send fail (true) or succeed (false), as a full queue or bus-off would. */
void fz_hal_set_refuse(lm_hal_port *port, bool refuse);
/** Frames sent through the port since the last clear, and the i-th of them. */
size_t fz_hal_sent_count(const lm_hal_port *port);
const lm_can_frame *fz_hal_sent(const lm_hal_port *port, size_t i);
/** Sends refused since the last clear. */
size_t fz_hal_refused_count(const lm_hal_port *port);
/** Frames the node took with lm_hal_can_receive() since the last clear, and the i-th. */
size_t fz_hal_taken_count(const lm_hal_port *port);
const lm_can_frame *fz_hal_taken(const lm_hal_port *port, size_t i);
/** Forget the sent, refused and taken records (queued frames stay). */
void fz_hal_clear_sent(lm_hal_port *port);

/** The frame set of docs/can_protocol.md, written out independently of the codec: the dlc
 *  of the message with identifier id, or -1 if id is not a protocol identifier. */
int fz_protocol_dlc(unsigned id);

#endif /* LOCOMATA_FUZZ_SUPPORT_H */
