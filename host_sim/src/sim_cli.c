#define _POSIX_C_SOURCE 200809L
#include "sim_cli.h"
#include "sim_err.h"
#include "sim_image.h"
#include "sim_inject.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

/* The help text: a printf format whose defaults are the SIM_DEFAULT_* values themselves. */
static void print_help(void)
{
    printf(
    "usage: host_sim [options]\n"
    "\n"
    "Simulate a locomata walking machine (default the quadruped of %s):\n"
    "an ODE model whose legs are CAN nodes running the firmware's leg-node code, driven over\n"
    "a virtual CAN bus by the firmware's controller node.  Prints a summary at the end (a\n"
    "table, or JSON with --json).\n"
    "\n"
    "gait and controller:\n"
    "  --gait NAME            gait from the firmware catalog (default %s; %s on a six-legged\n"
    "                         machine; see --list-gaits)\n"
    "  --gait-file FILE       gait from a JSON file: {\"matrix\": [\"0000\", ...], \"durations\":\n"
    "                         [2, 1, ...]} or {\"beta\": [\"11/12\", ...], \"phi\": [\"1/2\", ...],\n"
    "                         \"tau\": \"12\"} -- what `locomata theory convert --json` prints;\n"
    "                         a table not in the catalog is loaded into the controller node\n"
    "                         as its custom gait (lm_ctrlnode_init_gait) and selected over CAN\n"
    "  --controller KIND      sync | combinational | async | async_robust (default %s); a\n"
    "                         controller that cannot run the gait (combinational: not Markov;\n"
    "                         async, async_robust: not connected, no sensor position) is a\n"
    "                         usage error naming the reason, before anything runs\n"
    "  --cycle-time SECONDS   gait cycle time tau, 0.1..65.535 (default %g s); sets the hip's\n"
    "                         support-phase speed and the synchronous controllers' clock\n"
    "  --hip-speed-scale S    scale the hip rotation speeds of all legs by S, or per leg:\n"
    "                         LEG:S[,LEG:S...] e.g. 1:0.7,3:1.3; S in 0.05..20 (default %g);\n"
    "                         both the support (rearward) and the transfer (forward) speed\n"
    "  --transfer-speed-scale S  scale the TRANSFER phase of all legs by S, or per leg:\n"
    "                         LEG:S[,LEG:S...]: the hip's forward swing (times\n"
    "                         --hip-speed-scale) and the knee's raise and lower; the support\n"
    "                         speed is unchanged; S in 0.05..20 (default %g)\n"
    ,
    sim_machine_default_path, SIM_DEFAULT_GAIT, SIM_DEFAULT_GAIT_HEXAPOD,
    sim_ctrl_name(SIM_DEFAULT_CONTROLLER), SIM_DEFAULT_CYCLE_S, SIM_DEFAULT_SPEED_SCALE,
    SIM_DEFAULT_SPEED_SCALE);
    printf(
    "  --hip-rate-profile SPEC  the common support rate r(t): every leg's support (rearward)\n"
    "                         hip speed times r at simulation time t (the clock of the log\n"
    "                         and of --inject), on top of --hip-speed-scale; the transfer\n"
    "                         speeds are unchanged (default none: r = 1).  SPEC one of:\n"
    "      steps:T=S[,T=S...]            r = S from T seconds on (the first T 0, the Ts\n"
    "                                    increasing), e.g. steps:0=1,10=1.3,20=0.8\n"
    "      sine:mean=M,amp=A,period=P[,phase=F]  r = M + A sin(2 pi (t/P + F)), P in s,\n"
    "                                    F in cycles 0..1 (default 0)\n"
    "      walk:lo=L,hi=H,sigma=S,dt=D[,start=X][,seed=N]  a random walk: from X (default\n"
    "                                    (L+H)/2) every D s a normal(0, S) step, reflected\n"
    "                                    into [L, H], r linear between those points; its own\n"
    "                                    generator, seeded by N (default --seed): same SPEC,\n"
    "                                    same r(t)\n"
    "                         every rate (S, M-A..M+A, L, H, X) within 0.05..20; the summary\n"
    "                         gives r's min, max and mean over the walk (hip_rate_*)\n"
    "  --schedule \"T:GAIT[:TAU][,T:GAIT[:TAU]...]\"  change speed (and gait) while walking:\n"
    "                         at simulation time T (s, the clock of the log and --inject) the\n"
    "                         operator sends SET_CYCLE TAU (same GAIT: a speed change; the\n"
    "                         plant's support speed follows by tau_old/tau_new when the\n"
    "                         controller node takes it) or SELECT GAIT (a gait change: the\n"
    "                         node plays the planned transition, the plant's support speed\n"
    "                         follows its CTRL_STATUS; a change it cannot make is refused,\n"
    "                         FAULT BAD_CONFIG, and the machine walks on in the old gait).\n"
    "                         The first entry is at T 0: the initial gait and TAU (--gait and\n"
    "                         --cycle-time may be left out; given, they must agree); a TAU\n"
    "                         left out keeps the one before; T at most --settle + --duration;\n"
    "                         TAU 0.1..65.535; GAIT a catalog gait of the machine; only with\n"
    "                         --role both, not with --gait-file or --bench (default none).\n"
    "                         The summary lists each change (\"transitions\")\n"
    "  --list-gaits           list the catalog gaits with the machine's number of legs, and\n"
    "                         the controllers that take each, and exit (with --json: as JSON)\n"
    "\n"
    "machine:\n"
    "  --machine NAME|FILE    the machine description (geometry, masses, joint limits, actuator\n"
    "                         speeds, h-bit angles, legs and where they are mounted): a built-in\n"
    "                         name, %s (machines/NAME.json, built in), or a JSON file\n"
    "                         (default quadruped)\n"
    "\n",
    sim_machine_builtin_names());
    printf(
    "run:\n"
    "  --duration SECONDS     simulated walking time after START, 0..%g (default %g s)\n"
    "  --settle SECONDS       standing time before START is sent, 0.2..60 (default %g s)\n"
    "  --seed N               random seed, 0..%llu, for ODE and --inject (default %lu);\n"
    "                         same arguments + seed = same log\n"
    "  --step SECONDS         physics step, 0.0001..0.02 (default: the machine description's\n"
    "                         sim_step_s, 0.01 s for the quadruped, 0.008 s for the hexapod)\n"
    "  --control-period SECONDS  the leg nodes', the controller node's and the bus's tick: the\n"
    "                         firmware runs step/period times per physics step; a whole number\n"
    "                         of microseconds that divides --step (default: --step split into\n"
    "                         the fewest equal ticks of at most %g s)\n"
    "  --realtime             pace the simulation to the wall clock (default off: as fast as\n"
    "                         possible); implied for --role controller|plant\n"
    "  --bench                after the run, rebuild the same ODE world and replay the\n"
    "                         recorded leg commands with no firmware and no bus (bare ODE),\n"
    "                         and report both wall times (make bench uses it; not with\n"
    "                         --inject)\n"
    "  --time-every N         time the phases of every Nth physics step (collision, solver, model,\n"
    "                         firmware, bus, other: time_share and step_us in the summary),\n"
    "                         0..1000000; 0: none (the physics is the same) (default %d)\n"
    "  --trace FILE           write the model state every physics step as CSV (hip/knee angles,\n"
    "                         contacts, foot forces and positions, margin) with the ACT_CMD\n"
    "                         commands seen on the bus, for debugging\n"
    "  --record FILE          record the motion for `locomata view`: JSON Lines, format\n"
    "                         \"locomata-record\" version 1 -- a header (the machine's bodies\n"
    "                         and shapes, the gait), then a sample every 1/HZ s of simulated\n"
    "                         time from 0 to the end (body poses, joint angles, contacts,\n"
    "                         foot forces and positions, centre of mass, support polygon,\n"
    "                         stability margin, CTRL_STATUS, faults and --schedule\n"
    "                         transitions), then an end line; t_s + the header's t0_s is the\n"
    "                         --log timestamp (docs/simulator.md \"Recording the motion\");\n"
    "                         needs the plant (--role both or plant)\n"
    "  --record-rate HZ       --record's samples per simulated second, a whole number\n"
    "                         %u..%u (default %u)\n"
    "\n",
    SIM_MAX_DURATION_S, SIM_DEFAULT_DURATION_S, SIM_DEFAULT_SETTLE_S, SIM_MAX_SEED,
    SIM_DEFAULT_SEED,
    SIM_DEFAULT_CONTROL_MAX_S, SIM_DEFAULT_TIME_EVERY, SIM_RECORD_RATE_MIN_HZ,
    SIM_RECORD_RATE_MAX_HZ, SIM_DEFAULT_RECORD_RATE_HZ);
    printf(
    "bus:\n"
    "  --log FILE             write every CAN frame to FILE in candump -l format, timestamps\n"
    "                         = --log-epoch + simulation time\n"
    "  --log-epoch SECONDS    whole seconds added to the log's timestamps, 0..%llu\n"
    "                         (default %llu = 2023-11-14 22:13:20 UTC: a real date, so\n"
    "                         log2asc converts the log; every run with the same arguments\n"
    "                         still writes the same bytes)\n"
    "  --can IFACE            use the SocketCAN interface IFACE (e.g. vcan0) instead of the\n"
    "                         in-process bus; candump IFACE sees every frame (default\n"
    "                         in-process)\n"
    "  --role ROLE            both | controller | plant: run only the controller node or\n"
    "                         only the machine and its leg nodes (needs --can; start the\n"
    "                         plant first, with the same --gait/--cycle-time) (default both)\n"
    "\n"
    "fault injection (repeatable; docs/simulator.md \"Fault injection\"):\n"
    "  --inject SPEC          SPEC = KIND:PARAM,...@T or ...@T1..T2 (simulation seconds,\n"
    "                         0..%g, the clock of the log and of the faults' t_s; active from\n"
    "                         T to the end, or from T1 until T2):\n"
    "      stuck:leg=N,signal=S,value=0|1   a sensed input of leg N stuck; S one of h1 h2 h3\n"
    "                                       contact knee_raised knee_lowered\n"
    "      silent:node=legN|controller      the node's frames are lost (it does not know)\n"
    "      busoff:node=legN|controller      the node is bus-off: sends refused, receives nothing\n"
    "      drop:rate=R                      each frame lost with probability R (0..1)\n"
    "      garbage:rate=R                   after each frame, a random frame with probability R\n"
    "      delay:node=legN|controller,ms=M  the node's frames arrive M ms late (1..%g)\n"
    "      slow:leg=N,joint=hip|knee,scale=S  that joint's speeds times S (0.01..1)\n"
    "      jam:leg=N,joint=hip|knee         that joint stops where it is\n"
    "                         random draws are seeded from --seed: same arguments, same log;\n"
    "                         the summary lists each injection with its first fault, the delay\n"
    "                         to it and to the safe state (\"injections\")\n"
    "\n",
    (unsigned long long)SIM_MAX_LOG_EPOCH_S, (unsigned long long)SIM_DEFAULT_LOG_EPOCH_S,
    SIM_INJECT_MAX_T_S, SIM_INJECT_MAX_DELAY_MS);
    printf(
    "controller image (docs/simulator.md \"The controller image on the simulated machine\"):\n"
    "  --controller-image FILE  the controller node is FILE, an STM32F042 image (ELF, e.g.\n"
    "                         build/stm32f0/locomata-ctrl.elf of make firmware-stm32f0), run\n"
    "                         instruction by instruction on an emulated Cortex-M0 with models\n"
    "                         of its bxCAN, SysTick, RCC/flash and watchdog, on the\n"
    "                         controller's port of the same bus, in lockstep with the ticks;\n"
    "                         its configuration page is written from --gait's catalog id, the\n"
    "                         machine's min_support_legs and --control-period (a whole number\n"
    "                         of ms, 1..20); the summary gets an \"image\" section.  Needs the\n"
    "                         in-process bus and --role both; not with --gait-file or --can;\n"
    "                         with --schedule the plant follows the cycle time in the port's\n"
    "                         status word (default none: the host-built controller node)\n"
    "  --image-guard SECONDS  with --controller-image: a tick's frames for the controller reach\n"
    "                         the image's wire this long before the SysTick of its step, a\n"
    "                         whole number of us shorter than --control-period; the step must\n"
    "                         be over this long before the next tick's SysTick, or it overruns\n"
    "                         (default 0.0002 s)\n"
    "  --image-no-hse         the emulated board has no 8 MHz crystal (HSERDY never comes: the\n"
    "                         image falls back to HSI, reported as hse_fallback); only with\n"
    "                         --controller-image\n"
    "\n"
    "output:\n"
    "  --json                 print the summary as one JSON object; an error as\n"
    "                         {\"error\": MESSAGE}\n"
    "  --no-progress          no live progress line (it is shown only when stderr is a TTY)\n"
    "  -h, --help             this help\n"
    "\n"
    "Files: --log, --trace and --record are written to FILE.tmp.XXXXXX beside FILE and renamed\n"
    "to FILE when the run ends; after an error FILE is left untouched (an existing FILE that\n"
    "is not a regular file, e.g. /dev/stdout, is written directly).\n"
    "\n"
    "Exit status: 0 run completed (even if the machine fell: see the summary), 1 runtime error\n"
    "(e.g. no SocketCAN, a failed write), 2 usage error (bad option, unknown gait, bad gait or\n"
    "machine file, a gait the machine or the controller cannot take, bad --inject), 3\n"
    "firmware assertion, 130/143 stopped by SIGINT/SIGTERM (the log is complete up to the\n"
    "stop, the summary is printed).  docs/simulator.md describes the model, the bus and the\n"
    "summary.\n");
}

void sim_usage_error(const char *fmt, ...)
{
    char msg[512];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    sim_err("%s", msg);
    sim_err_hint("(host_sim --help lists the options)\n");
    sim_exit(2);
}

const char *sim_ctrl_name(lm_ctrl_kind k)
{
    switch (k) {
    case LM_CTRL_SYNC:
        return "sync";
    case LM_CTRL_COMBINATIONAL:
        return "combinational";
    case LM_CTRL_ASYNC:
        return "async";
    case LM_CTRL_ASYNC_ROBUST:
        return "async_robust";
    case LM_CTRL_KIND_COUNT:
        break;
    }
    return "?";
}

static double parse_seconds(const char *opt, const char *v, double lo, double hi)
{
    char *end = NULL;
    errno = 0;
    double x = strtod(v, &end);
    if (end == v || *end != '\0' || errno != 0 || !isfinite(x)) {
        sim_usage_error("%s: '%s' is not a number", opt, v);
    }
    if (x < lo || x > hi) {
        sim_usage_error("%s: %s is outside %g..%g", opt, v, lo, hi);
    }
    return x;
}

void sim_cli_timing(sim_options *o, double machine_step_s, const char *machine_name)
{
    if (o->step_s <= 0.0) {
        if (!(machine_step_s >= SIM_STEP_MIN_S && machine_step_s <= SIM_STEP_MAX_S)) {
            sim_usage_error("machine '%s': sim_step_s %g is outside --step's range %g..%g",
                            machine_name, machine_step_s, SIM_STEP_MIN_S, SIM_STEP_MAX_S);
        }
        o->step_s = machine_step_s;
    }
    /* the control period: whole microseconds, a whole number of ticks per physics step */
    const long step_us = lround(o->step_s * 1e6);
    if (o->control_s > 0.0) {
        const long tick_us = lround(o->control_s * 1e6);
        if (tick_us > step_us || step_us % tick_us != 0 ||
            fabs(o->control_s * 1e6 - (double)tick_us) > 1e-6) {
            sim_usage_error("--control-period: %g s does not divide --step %g s into whole "
                            "ticks (a whole number of microseconds, at most the step)",
                            o->control_s, o->step_s);
        }
        o->ticks_per_step = (unsigned)(step_us / tick_us);
    } else {
        long n = (long)ceil((double)step_us / (SIM_DEFAULT_CONTROL_MAX_S * 1e6) - 1e-9);
        n = n < 1 ? 1 : n;
        while (step_us % n != 0) {
            n++;
        }
        o->ticks_per_step = (unsigned)n;
    }
    o->control_s = (double)(step_us / (long)o->ticks_per_step) * 1e-6;
}

/* A per-leg scale option: S for every leg, or LEG:S[,LEG:S...] (the others 1). */
static void per_leg_scale(const char *opt, const char *v, int legs, double out[SIM_MAX_LEGS])
{
    const double lo = 0.05, hi = 20.0;
    for (int i = 0; i < SIM_MAX_LEGS; i++) {
        out[i] = SIM_DEFAULT_SPEED_SCALE;
    }
    if (v == NULL) {
        return;
    }
    if (strchr(v, ':') == NULL) {
        double s = parse_seconds(opt, v, lo, hi);
        for (int i = 0; i < SIM_MAX_LEGS; i++) {
            out[i] = s;
        }
        return;
    }
    char buf[256];
    if (strlen(v) >= sizeof buf) {
        sim_usage_error("%s: argument too long", opt);
    }
    strcpy(buf, v);
    char *save = NULL;
    for (char *tok = strtok_r(buf, ",", &save); tok != NULL; tok = strtok_r(NULL, ",", &save)) {
        char *colon = strchr(tok, ':');
        if (colon == NULL) {
            sim_usage_error("%s: '%s' is not LEG:SCALE", opt, tok);
        }
        *colon = '\0';
        char *end = NULL;
        long leg = strtol(tok, &end, 10);
        if (end == tok || *end != '\0' || leg < 1 || leg > legs) {
            sim_usage_error("%s: leg '%s' is not 1..%d", opt, tok, legs);
        }
        out[leg - 1] = parse_seconds(opt, colon + 1, lo, hi);
    }
}

void sim_cli_speed_scale(sim_options *o, int legs)
{
    per_leg_scale("--hip-speed-scale", o->speed_scale_arg, legs, o->speed_scale);
    per_leg_scale("--transfer-speed-scale", o->transfer_scale_arg, legs, o->transfer_scale);
}

uint32_t sim_cli_image_period_us(const sim_options *o)
{
    long us = lround(o->control_s * 1e6);
    if (us % 1000 != 0 || us < 1000 || us > 20000) {
        sim_usage_error("--control-period %g s: with --controller-image the control period is "
                        "the image's step period, a whole number of ms 1..20 (its configuration "
                        "page's step_period_us)",
                        o->control_s);
    }
    const double guard_us = o->image_guard_s * 1e6;
    if (fabs(guard_us - (double)lround(guard_us)) > 1e-6 || lround(guard_us) >= us) {
        sim_usage_error("--image-guard %g s: a whole number of microseconds shorter than the "
                        "control period (%ld us)",
                        o->image_guard_s, us);
    }
    return (uint32_t)us;
}

/* A separate value that is an option: "--x" or "-x" (a letter), not a number like "-5". */
static bool looks_like_option(const char *v)
{
    return v[0] == '-' && (v[1] == '-' || (v[1] >= 'a' && v[1] <= 'z') ||
                           (v[1] >= 'A' && v[1] <= 'Z'));
}

void sim_cli_parse(int argc, char **argv, sim_options *o)
{
    memset(o, 0, sizeof *o);
    /* errors under --json are JSON too, also those found before --json is reached */
    for (int i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--json") == 0) {
            sim_err_json(true);
        }
    }
    o->gait_name = NULL; /* the machine's default (sim_gaits_default) */
    o->controller = SIM_DEFAULT_CONTROLLER;
    o->duration_s = SIM_DEFAULT_DURATION_S;
    o->cycle_s = SIM_DEFAULT_CYCLE_S;
    o->seed = SIM_DEFAULT_SEED;
    o->role = SIM_ROLE_BOTH;
    o->step_s = 0.0; /* the machine's sim_step_s (sim_cli_timing) */
    o->iterations = SIM_DEFAULT_ITERATIONS;
    o->time_every = SIM_DEFAULT_TIME_EVERY;
    o->settle_s = SIM_DEFAULT_SETTLE_S;
    o->log_epoch_s = SIM_DEFAULT_LOG_EPOCH_S;
    for (int i = 0; i < SIM_MAX_LEGS; i++) {
        o->speed_scale[i] = SIM_DEFAULT_SPEED_SCALE;
        o->transfer_scale[i] = SIM_DEFAULT_SPEED_SCALE;
    }
    bool gait_given = false, no_progress = false, record_rate_given = false;
    bool image_guard_given = false;
    o->record_rate_hz = SIM_DEFAULT_RECORD_RATE_HZ;
    o->image_guard_s = SIM_IMAGE_GUARD_US * 1e-6;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        /* options with a value accept "--opt VALUE" and "--opt=VALUE" */
        const char *val = NULL;
        char name[64];
        const char *eq = strchr(a, '=');
        if (strncmp(a, "--", 2) == 0 && eq != NULL && (size_t)(eq - a) < sizeof name) {
            memcpy(name, a, (size_t)(eq - a));
            name[eq - a] = '\0';
            val = eq + 1;
        } else {
            snprintf(name, sizeof name, "%s", a);
        }
#define NEED_VALUE()                                                                      \
    do {                                                                                  \
        if (val == NULL) {                                                                \
            if (i + 1 >= argc) {                                                          \
                sim_usage_error("%s needs a value", name);                                \
            }                                                                             \
            val = argv[++i];                                                              \
            if (looks_like_option(val)) {                                                 \
                sim_usage_error("%s needs a value, got the option '%s' (write %s=VALUE for " \
                                "a value that starts with '-')",                          \
                                name, val, name);                                         \
            }                                                                             \
        }                                                                                 \
    } while (0)
        if (strcmp(name, "-h") == 0 || strcmp(name, "--help") == 0) {
            print_help();
            if (fflush(stdout) != 0 || ferror(stdout)) {
                sim_err("--help: stdout could not be written: %s", strerror(errno));
                exit(1);
            }
            exit(0);
        } else if (strcmp(name, "--gait") == 0) {
            NEED_VALUE();
            o->gait_name = val;
            gait_given = true;
        } else if (strcmp(name, "--gait-file") == 0) {
            NEED_VALUE();
            o->gait_file = val;
        } else if (strcmp(name, "--controller") == 0) {
            NEED_VALUE();
            /* every kind the firmware has, by the name sim_ctrl_name() gives it */
            unsigned k = 0;
            while (k < (unsigned)LM_CTRL_KIND_COUNT &&
                   strcmp(val, sim_ctrl_name((lm_ctrl_kind)k)) != 0) {
                k++;
            }
            if (k == (unsigned)LM_CTRL_KIND_COUNT) {
                sim_usage_error("--controller: '%s' is not one of sync, combinational, async, "
                                "async_robust",
                                val);
            }
            o->controller = (lm_ctrl_kind)k;
        } else if (strcmp(name, "--duration") == 0) {
            NEED_VALUE();
            o->duration_s = parse_seconds(name, val, 0.0, SIM_MAX_DURATION_S);
        } else if (strcmp(name, "--settle") == 0) {
            NEED_VALUE();
            o->settle_s = parse_seconds(name, val, 0.2, 60.0);
        } else if (strcmp(name, "--cycle-time") == 0) {
            NEED_VALUE();
            /* CTRL_CMD carries the cycle time as uint16 milliseconds */
            o->cycle_s = parse_seconds(name, val, 0.1, 65.535);
            o->cycle_given = true;
        } else if (strcmp(name, "--schedule") == 0) {
            NEED_VALUE();
            o->schedule = val; /* parsed once the machine is known (sim_schedule.h) */
        } else if (strcmp(name, "--hip-speed-scale") == 0) {
            NEED_VALUE();
            o->speed_scale_arg = val; /* read by sim_cli_speed_scale once the machine is known */
        } else if (strcmp(name, "--transfer-speed-scale") == 0) {
            NEED_VALUE();
            o->transfer_scale_arg = val; /* read by sim_cli_speed_scale, as above */
        } else if (strcmp(name, "--hip-rate-profile") == 0) {
            NEED_VALUE();
            o->rate_profile = val; /* parsed once --seed is known (sim_rate.h) */
        } else if (strcmp(name, "--seed") == 0) {
            NEED_VALUE();
            char *end = NULL;
            errno = 0;
            /* digits only: strtoull would skip leading spaces and wrap " -5" round */
            unsigned long long s = strtoull(val, &end, 10);
            if (!(val[0] >= '0' && val[0] <= '9') || *end != '\0' || errno != 0 ||
                s > SIM_MAX_SEED) {
                sim_usage_error("--seed: '%s' is not a whole number 0..%llu", val,
                                (unsigned long long)SIM_MAX_SEED);
            }
            o->seed = (unsigned long)s;
        } else if (strcmp(name, "--step") == 0) {
            NEED_VALUE();
            o->step_s = parse_seconds(name, val, SIM_STEP_MIN_S, SIM_STEP_MAX_S);
        } else if (strcmp(name, "--control-period") == 0) {
            NEED_VALUE();
            o->control_s = parse_seconds(name, val, 0.0001, 0.02);
        } else if (strcmp(name, "--iterations") == 0) {
            NEED_VALUE();
            o->iterations = (int)parse_seconds(name, val, 0, 1000);
            if ((double)o->iterations != strtod(val, NULL)) {
                sim_usage_error("--iterations: '%s' is not a whole number", val);
            }
        } else if (strcmp(name, "--time-every") == 0) {
            NEED_VALUE();
            o->time_every = (int)parse_seconds(name, val, 0, 1000000);
            if ((double)o->time_every != strtod(val, NULL)) {
                sim_usage_error("--time-every: '%s' is not a whole number", val);
            }
        } else if (strcmp(name, "--log") == 0) {
            NEED_VALUE();
            o->log_path = val;
        } else if (strcmp(name, "--log-epoch") == 0) {
            NEED_VALUE();
            char *end = NULL;
            errno = 0;
            unsigned long long e = strtoull(val, &end, 10);
            if (end == val || *end != '\0' || errno != 0 || val[0] == '-' || val[0] == '+' ||
                e > SIM_MAX_LOG_EPOCH_S) {
                sim_usage_error("--log-epoch: '%s' is not a whole number of seconds 0..%llu", val,
                                (unsigned long long)SIM_MAX_LOG_EPOCH_S);
            }
            o->log_epoch_s = (uint64_t)e;
        } else if (strcmp(name, "--machine") == 0) {
            NEED_VALUE();
            o->machine_path = val;
        } else if (strcmp(name, "--can") == 0) {
            NEED_VALUE();
            if (val[0] == '\0') {
                sim_usage_error("--can needs an interface name, e.g. vcan0");
            }
            o->can_iface = val;
        } else if (strcmp(name, "--role") == 0) {
            NEED_VALUE();
            if (strcmp(val, "both") == 0) {
                o->role = SIM_ROLE_BOTH;
            } else if (strcmp(val, "controller") == 0) {
                o->role = SIM_ROLE_CONTROLLER;
            } else if (strcmp(val, "plant") == 0) {
                o->role = SIM_ROLE_PLANT;
            } else {
                sim_usage_error("--role: '%s' is not one of both, controller, plant", val);
            }
        } else if (strcmp(name, "--realtime") == 0 && val == NULL) {
            o->realtime = true;
        } else if (strcmp(name, "--json") == 0 && val == NULL) {
            o->json = true;
        } else if (strcmp(name, "--list-gaits") == 0 && val == NULL) {
            o->list_gaits = true;
        } else if (strcmp(name, "--bench") == 0 && val == NULL) {
            o->bench = true;
        } else if (strcmp(name, "--inject") == 0) {
            NEED_VALUE();
            if (o->ninject >= SIM_MAX_INJECT_OPTS) {
                sim_usage_error("--inject: at most %d", SIM_MAX_INJECT_OPTS);
            }
            o->inject[o->ninject++] = val; /* parsed once the machine is known (sim_inject.h) */
        } else if (strcmp(name, "--trace") == 0) {
            NEED_VALUE();
            o->trace_path = val;
        } else if (strcmp(name, "--record") == 0) {
            NEED_VALUE();
            o->record_path = val;
        } else if (strcmp(name, "--record-rate") == 0) {
            NEED_VALUE();
            double hz = parse_seconds(name, val, SIM_RECORD_RATE_MIN_HZ, SIM_RECORD_RATE_MAX_HZ);
            if (hz != floor(hz)) {
                sim_usage_error("--record-rate: '%s' is not a whole number of Hz", val);
            }
            o->record_rate_hz = (unsigned)hz;
            record_rate_given = true;
        } else if (strcmp(name, "--controller-image") == 0) {
            NEED_VALUE();
            o->controller_image = val;
        } else if (strcmp(name, "--image-no-hse") == 0 && val == NULL) {
            o->image_no_hse = true;
        } else if (strcmp(name, "--image-guard") == 0) {
            NEED_VALUE();
            o->image_guard_s = parse_seconds(name, val, 0.000001, 0.02);
            image_guard_given = true;
        } else if (strcmp(name, "--no-progress") == 0 && val == NULL) {
            no_progress = true;
        } else if (name[0] == '-') {
            sim_usage_error("unknown option '%s'", a);
        } else {
            sim_usage_error("unexpected argument '%s'", a);
        }
#undef NEED_VALUE
    }
    if (o->gait_file != NULL && gait_given) {
        sim_usage_error("give --gait or --gait-file, not both");
    }
    if (image_guard_given && o->controller_image == NULL) {
        sim_usage_error("--image-guard is when the image's frames reach its wire: it needs "
                        "--controller-image FILE");
    }
    if (o->image_no_hse && o->controller_image == NULL) {
        sim_usage_error("--image-no-hse is a property of the emulated board: it needs "
                        "--controller-image FILE");
    }
    if (o->controller_image != NULL) {
        const char *img = o->controller_image;
        if (o->gait_file != NULL) {
            sim_usage_error("--controller-image %s: the image boots a catalog gait from its "
                            "configuration page: not with --gait-file (custom gaits are the "
                            "host-built node's)",
                            img);
        }
        if (o->role != SIM_ROLE_BOTH) {
            sim_usage_error("--controller-image %s: the image is the controller node of this "
                            "process, in lockstep with the plant: --role both only (not --role "
                            "%s)",
                            img, o->role == SIM_ROLE_PLANT ? "plant" : "controller");
        }
        if (o->can_iface != NULL) {
            sim_usage_error("--controller-image %s: the lockstep needs the in-process bus: not "
                            "with --can %s",
                            img, o->can_iface);
        }
    }
    if (o->role != SIM_ROLE_BOTH && o->can_iface == NULL) {
        sim_usage_error("--role %s needs --can IFACE (separate processes share a SocketCAN bus)",
                        o->role == SIM_ROLE_PLANT ? "plant" : "controller");
    }
    if (o->bench && o->role == SIM_ROLE_CONTROLLER) {
        sim_usage_error("--bench replays the physics: it needs the plant (--role both or plant)");
    }
    if (record_rate_given && o->record_path == NULL) {
        sim_usage_error("--record-rate needs --record FILE");
    }
    if (o->record_path != NULL && o->role == SIM_ROLE_CONTROLLER) {
        sim_usage_error("--record records the machine's motion: it needs the plant (--role both "
                        "or plant)");
    }
    if (o->schedule != NULL && o->gait_file != NULL) {
        sim_usage_error("--schedule names catalog gaits: not with --gait-file");
    }
    if (o->schedule != NULL && o->role != SIM_ROLE_BOTH) {
        sim_usage_error("--schedule needs --role both (the operator and the plant's support "
                        "speed in one process)");
    }
    if (o->schedule != NULL && o->bench) {
        sim_usage_error("--bench replays a run without a schedule: not with --schedule");
    }
    if (o->role != SIM_ROLE_BOTH) {
        o->realtime = true;
    }
    o->progress = !no_progress && isatty(STDERR_FILENO);
}
