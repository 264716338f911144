/*
 * emu_run: run an image on the emulated STM32F042 (host_sim/src/emu_mcu.c) by itself and print
 * what happened as JSON: the test driver of tests/python/test_emu_core.py (hand-assembled
 * snippets: exceptions, tail-chaining, PRIMASK, WFI, NVIC priorities, SYSRESETREQ, the IWDG)
 * and of the cycle model's comparison with tests/m0/emulator.py.
 *
 *   emu_run IMAGE.elf [--ms MS] [--bkpt-halts] [--no-hse] [--measure SYMBOL]
 *                     [--config HEX] [--read SYMBOL[:WORDS]]... [--cycles-of ADDR:LEN]
 *
 * --ms: emulated milliseconds to run (default 10); --bkpt-halts: BKPT ends the run;
 * --measure: count the cycles of each call of SYMBOL; --config: the configuration page's
 * bytes (hex); --read: the words of SYMBOL after the run (its ELF size, or WORDS); --cycles-of: instead of running,
 * the cycle model's cost of every instruction in ADDR..ADDR+LEN (one JSON object per line).
 * Exit 0; 1 with {"error": ...} after an emulation error; 2 for a usage error.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <unicorn/unicorn.h>

#include "emu_mcu.h"

static void usage(const char *why)
{
    fprintf(stderr, "emu_run: %s\nusage: emu_run IMAGE.elf [--ms MS] [--bkpt-halts] [--no-hse] "
                    "[--measure SYMBOL] [--config HEX] [--read SYMBOL]... [--cycles-of ADDR:LEN]\n",
            why);
    exit(2);
}

static void json_str(const char *s)
{
    putchar('"');
    for (; *s != '\0'; s++) {
        if (*s == '"' || *s == '\\') {
            printf("\\%c", *s);
        } else if ((unsigned char)*s < 0x20) {
            printf("\\u%04x", (unsigned)(unsigned char)*s);
        } else {
            putchar(*s);
        }
    }
    putchar('"');
}

static void stat(const char *name, const emu_stat *s)
{
    printf("  \"%s\": {\"n\": %llu, \"min\": %llu, \"max\": %llu, \"mean\": %.3f},\n", name,
           (unsigned long long)s->n, (unsigned long long)s->min, (unsigned long long)s->max,
           s->n > 0 ? s->sum / (double)s->n : 0.0);
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        usage("no image");
    }
    const char *path = argv[1];
    double ms = 10.0;
    emu_mcu_config cfg;
    memset(&cfg, 0, sizeof cfg);
    cfg.step_period_us = 1000;
    const char *reads[16];
    int nreads = 0;
    uint8_t config[64];
    const char *cycles_of = NULL;
    for (int i = 2; i < argc; i++) {
        const char *a = argv[i];
        const char *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (strcmp(a, "--ms") == 0 && v != NULL) {
            ms = atof(v);
            i++;
        } else if (strcmp(a, "--bkpt-halts") == 0) {
            cfg.bkpt_halts = true;
        } else if (strcmp(a, "--no-hse") == 0) {
            cfg.hse_absent = true;
        } else if (strcmp(a, "--measure") == 0 && v != NULL) {
            cfg.measure = v;
            i++;
        } else if (strcmp(a, "--read") == 0 && v != NULL && nreads < 16) {
            reads[nreads++] = v;
            i++;
        } else if (strcmp(a, "--cycles-of") == 0 && v != NULL) {
            cycles_of = v;
            i++;
        } else if (strcmp(a, "--config") == 0 && v != NULL) {
            size_t n = strlen(v) / 2;
            if (n > sizeof config || strlen(v) % 2 != 0) {
                usage("--config: an even number of hex digits, at most 128");
            }
            for (size_t k = 0; k < n; k++) {
                unsigned b;
                if (sscanf(v + 2 * k, "%2x", &b) != 1) {
                    usage("--config: not hex");
                }
                config[k] = (uint8_t)b;
            }
            cfg.config = config;
            cfg.config_len = n;
            i++;
        } else {
            usage("unknown option");
        }
    }
    char err[1024];
    emu_mcu *m = emu_mcu_open(path, &cfg, err, sizeof err);
    if (m == NULL) {
        printf("{\"error\": ");
        json_str(err);
        printf("}\n");
        fprintf(stderr, "emu_run: %s\n", err);
        return 1;
    }
    if (cycles_of != NULL) {
        unsigned long addr, len;
        if (sscanf(cycles_of, "%lx:%lx", &addr, &len) != 2) {
            usage("--cycles-of ADDR:LEN (hex)");
        }
        for (unsigned long a = addr; a < addr + len;) {
            unsigned cyc, taken;
            char mn[96];
            unsigned size = emu_mcu_insn_cost(m, (uint32_t)a, &cyc, &taken, mn, sizeof mn);
            if (size == 0) {
                a += 2;
                continue;
            }
            printf("{\"addr\": %lu, \"size\": %u, \"cycles\": %u, \"taken\": %u, \"insn\": ", a,
                   size, cyc, taken);
            json_str(mn);
            printf("}\n");
            a += size;
        }
        emu_mcu_close(m);
        return 0;
    }
    emu_run_result r = emu_mcu_run(m, (uint64_t)(ms * 1e6), false);
    emu_mcu_stats s;
    emu_mcu_stats_get(m, &s);
    printf("{\n");
    if (r == EMU_RUN_ERROR) {
        printf("  \"error\": ");
        json_str(emu_mcu_error(m));
        printf(",\n");
        fprintf(stderr, "emu_run: %s\n", emu_mcu_error(m));
    }
    printf("  \"halted\": %s,\n", r == EMU_RUN_HALTED ? "true" : "false");
    printf("  \"pc\": %u,\n", (unsigned)emu_mcu_reg(m, UC_ARM_REG_PC));
    printf("  \"cycles\": %llu, \"instructions\": %llu, \"now_ns\": %llu,\n",
           (unsigned long long)s.cycles, (unsigned long long)s.instructions,
           (unsigned long long)s.now_ns);
    printf("  \"hclk_hz\": %u, \"pclk_hz\": %u, \"flash_latency\": %u,\n", (unsigned)s.hclk_hz,
           (unsigned)s.pclk_hz, s.flash_latency);
    printf("  \"exceptions\": %llu, \"tail_chains\": %llu,\n", (unsigned long long)s.exceptions,
           (unsigned long long)s.tail_chains);
    printf("  \"resets_iwdg\": %u, \"resets_software\": %u, \"wraps\": %u,\n",
           (unsigned)s.resets_iwdg, (unsigned)s.resets_software, (unsigned)s.wraps);
    stat("latency_systick", &s.latency_systick);
    stat("latency_can", &s.latency_can);
    stat("step_cycles", &s.step_cycles);
    printf("  \"measured\": [");
    for (unsigned k = 0; k < s.nmeasured; k++) {
        printf("%s%llu", k ? ", " : "", (unsigned long long)s.measured[k]);
    }
    printf("],\n  \"read\": {");
    for (int k = 0; k < nreads; k++) {
        uint32_t addr, size;
        char name[128];
        snprintf(name, sizeof name, "%s", reads[k]);
        char *colon = strchr(name, ':');
        unsigned words = 0;
        if (colon != NULL) {
            *colon = '\0';
            words = (unsigned)atoi(colon + 1);
        }
        printf("%s", k ? ", " : "");
        json_str(name);
        printf(": [");
        if (emu_mcu_symbol(m, name, &addr, &size)) {
            size = words > 0 ? 4u * words : size == 0 ? 4u : size;
            for (uint32_t o = 0; o + 4 <= size && o < 256; o += 4) {
                uint32_t w = 0;
                (void)emu_mcu_read(m, addr + o, &w, 4);
                printf("%s%u", o ? ", " : "", (unsigned)w);
            }
        }
        printf("]");
    }
    printf("}\n}\n");
    emu_mcu_close(m);
    return r == EMU_RUN_ERROR ? 1 : 0;
}
