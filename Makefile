# locomata — the one Makefile.  `make test` installs what is missing, builds
# everything with warnings as errors and runs every suite; `make tools` installs
# the Python CLI into .venv/.  See README.md and docs/building.md.

BUILD   ?= build
# `make V=1` shows full compiler command lines.
V ?= 0
ifeq ($(V),0)
Q := @
else
Q :=
endif
VENV    ?= .venv
PYTHON  ?= python3
CC      := gcc
ARM_CC  := arm-none-eabi-gcc
ARM_SIZE:= arm-none-eabi-size
ARM_NM  := arm-none-eabi-nm
ARM_OBJCOPY := arm-none-eabi-objcopy

# Debian packages, by what needs them (installed by scripts/ensure-apt.sh).
APT_HOST  := gcc make python3-venv python3-dev valgrind
APT_CROSS := gcc-arm-none-eabi libnewlib-arm-none-eabi
APT_SIM   := libode-dev libcjson-dev pkg-config libelf-dev
APT_CAN   := can-utils qemu-system-x86 busybox-static kmod cpio
APT_FUZZ  := clang libclang-rt-14-dev
# headless chromium loads `locomata view`'s pages in tests/python/test_view_html.py; ffmpeg
# writes its videos (tests/python/test_view_media.py)
APT_VIEW  := chromium ffmpeg
APT_ALL   := $(APT_HOST) $(APT_CROSS) $(APT_SIM) $(APT_CAN) $(APT_FUZZ) $(APT_VIEW)

# ---------------------------------------------------------------------------
# Warnings: Unity's example set plus the stricter ones from docs/building.md.
# -Wswitch-enum (every enumerator listed) instead of -Wswitch-default: state
# machines list every state and have no default, so a missing state is an error.
WARN := -Wall -Wextra -Werror -pedantic -Wshadow -Wconversion -Wsign-conversion \
        -Wswitch-enum -Wstrict-prototypes -Wmissing-prototypes -Wold-style-definition \
        -Wundef -Wcast-qual -Wcast-align -Wpointer-arith -Wwrite-strings \
        -Wdouble-promotion -Wformat=2 -Wvla -Wredundant-decls -Wnested-externs
CSTD := -std=c11
FW_INC := -Ifirmware/include

# The firmware proper: freestanding, no floating point (on x86 -mgeneral-regs-only
# turns any float or double into a compile error), no heap, no OS.
FW_SRCS    := $(sort $(wildcard firmware/src/*.c))
FW_HDRS    := $(wildcard firmware/include/locomata/*.h)
FW_CFLAGS  := $(CSTD) $(WARN) -Wfloat-equal -ffreestanding -mgeneral-regs-only -O2 $(FW_INC)
ARM_CFLAGS := $(CSTD) $(WARN) -Wfloat-equal -ffreestanding -mcpu=cortex-m0 -mthumb -Os \
              -ffunction-sections -fdata-sections $(FW_INC)

# Unit tests: one Unity binary per tests/unit/test_*.c, linked with all firmware
# sources, tests/support/*.c (the fake HAL) and Unity, under ASan + UBSan.
UNITY_DIR   := $(BUILD)/third_party/unity
SAN         := -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
TEST_CFLAGS := $(CSTD) $(WARN) -O1 -g $(SAN) $(FW_INC) -Itests/support -I$(UNITY_DIR) \
               -I$(BUILD)/gen -DUNITY_INCLUDE_DOUBLE
TEST_SRCS   := $(sort $(wildcard tests/unit/test_*.c))
TEST_BINS   := $(patsubst tests/unit/%.c,$(BUILD)/unit/%,$(TEST_SRCS))
SUPPORT_SRCS:= $(sort $(wildcard tests/support/*.c))
FW_TEST_OBJS:= $(patsubst firmware/src/%.c,$(BUILD)/unit/fw/%.o,$(FW_SRCS)) \
               $(patsubst tests/support/%.c,$(BUILD)/unit/support/%.o,$(SUPPORT_SRCS)) \
               $(patsubst %,$(BUILD)/unit/stm32f0/%.o,bxcan_config config_page)
# Shared test vectors: tests/vectors/NAME.json becomes $(BUILD)/gen/NAME_vectors.h
# through scripts/gen_NAME_vectors.py, so C and Python read the same truth.
VEC_GENS := $(wildcard scripts/gen_*_vectors.py)
GEN_HDRS := $(patsubst scripts/gen_%_vectors.py,$(BUILD)/gen/%_vectors.h,$(VEC_GENS))

VENV_STAMP := $(VENV)/.locomata-installed

# ---------------------------------------------------------------------------
# Every target a user runs is listed, with what it does, by `make help` (the `## ` text after
# its prerequisites).  Targets by group: dependencies; the firmware builds; the test suites
# (each one of TEST_SUITES below); the host simulator; benchmarks; cleaning.
.PHONY: all help test tools deps apt venv unity three catalog transitions doc-examples \
        firmware firmware-cross firmware-stm32f0 unit unit-m0 firmware-m0 pytest scanner-asan lint e2e test-vcan \
        sim sim-deps emu-run bench bench-image bench-firmware bench-analyze bench-sim bench-step bench-runs bench-mujoco bench-sweep study-rates fault-sweep walk-map readme-gifs fuzz fuzz-short \
        fuzz-build fuzz-build-fast fuzz-deps clean distclean

all: firmware unit ## the firmware's host build and the Unity tests (the default)

# Keep intermediate objects (pattern-rule chains) between runs.
.SECONDARY:

help: ## this list
	@awk 'BEGIN {FS = ":[^#]*## "} /^[a-z][a-z0-9-]*:.*## / {printf "  %-15s %s\n", $$1, $$2}' \
	    $(firstword $(MAKEFILE_LIST))

# ---------------------------------------------------------------------------
# Dependencies: each step checks before it installs, so a second run is quiet.
deps: apt venv unity ## the Debian packages, .venv and Unity (what a fresh machine needs)

apt: ## the Debian packages (APT_ALL) that are missing
	@scripts/ensure-apt.sh $(APT_ALL)

venv: $(VENV_STAMP) ## .venv with the pinned Python packages and locomata (editable)
# The editable install also compiles the C scanner tools/locomata/_candump.c with the
# project's warnings as errors (tools/setup.py reads LOCOMATA_CFLAGS).
$(VENV_STAMP): tools/requirements.lock tools/pyproject.toml tools/setup.py tools/locomata/_candump.c
	@scripts/ensure-apt.sh python3-venv python3-dev
	@test -x $(VENV)/bin/python || $(PYTHON) -m venv $(VENV)
	$(VENV)/bin/python -m pip install --quiet --disable-pip-version-check -r tools/requirements.lock
	LOCOMATA_CFLAGS="$(CSTD) $(WARN)" $(VENV)/bin/python -m pip install --quiet \
	    --disable-pip-version-check --no-deps --no-build-isolation -e tools
	@touch $@

tools: venv ## install the locomata CLI into .venv and print its version
	@$(VENV)/bin/locomata --version

# three.js for `locomata view` is vendored in tools/locomata/data/ (docs/view.md); `make three`
# checks the copy against npm's three@0.170.0 (network; not part of `make test`).
three: ## check the vendored three.js against npm's three@0.170.0 (scripts/check-three.sh)
	@scripts/check-three.sh

unity: $(UNITY_DIR)/.verified ## fetch and verify the pinned Unity sources
$(UNITY_DIR)/.verified: scripts/fetch-unity.sh
	@PYTHON=$(PYTHON) scripts/fetch-unity.sh $(UNITY_DIR)

# The firmware's gait catalog is generated from the Python one (committed; a pytest
# checks it is current).
catalog: ## regenerate firmware/src/gait_catalog.c from the Python catalog
	$(PYTHON) scripts/gen_catalog_c.py > firmware/src/gait_catalog.c.tmp
	mv firmware/src/gait_catalog.c.tmp firmware/src/gait_catalog.c

# The firmware's table of gait-transition plans is generated by the theory's planner
# (committed; tests/python/test_transition_table_c.py checks it is current).  About a
# minute of CPU: every pair of catalog gaits at nine return times.
transitions: venv ## regenerate firmware/src/transition_catalog.c (the transition plans) with the planner
	$(VENV)/bin/python scripts/gen_transitions_c.py > firmware/src/transition_catalog.c.tmp
	mv firmware/src/transition_catalog.c.tmp firmware/src/transition_catalog.c

# ---------------------------------------------------------------------------
# Suite firmware: the host build (proves -ffreestanding, no float).
firmware: $(patsubst firmware/src/%.c,$(BUILD)/fw/%.o,$(FW_SRCS)) ## suite: the firmware, host build (freestanding, no float)
$(BUILD)/fw/%.o: firmware/src/%.c $(FW_HDRS)
	@mkdir -p $(@D)
	@echo "  CC      $<"
	$(Q)$(CC) $(FW_CFLAGS) -c $< -o $@

# ---------------------------------------------------------------------------
# Suite firmware-cross: the Cortex-M0 build (docs/firmware.md): every firmware source plus
# the blank port, compiled with ARM_CFLAGS and linked with no C library and no start files;
# only libgcc (integer division) and newlib's mem* functions may be pulled in, no soft-float
# helper may appear, and the firmware may include no system header but the four
# freestanding ones.
ARM_DIR        := $(BUILD)/arm
BLANK_DIR      := firmware/port/blank
BLANK_SRCS     := $(sort $(wildcard $(BLANK_DIR)/*.c))
ARM_FW_OBJS    := $(patsubst firmware/src/%.c,$(ARM_DIR)/fw/%.o,$(FW_SRCS))
ARM_BLANK_OBJS := $(patsubst $(BLANK_DIR)/%.c,$(ARM_DIR)/blank/%.o,$(BLANK_SRCS))
ARM_LDFLAGS    := -mcpu=cortex-m0 -mthumb -nostdlib -nostartfiles -Wl,--gc-sections \
                  -T $(BLANK_DIR)/blank.ld

$(ARM_DIR)/fw/%.o: firmware/src/%.c $(FW_HDRS)
	@mkdir -p $(@D)
	@echo "  ARM-CC  $<"
	$(Q)$(ARM_CC) $(ARM_CFLAGS) -c $< -o $@

$(ARM_DIR)/blank/%.o: $(BLANK_DIR)/%.c $(FW_HDRS) $(wildcard $(BLANK_DIR)/*.h)
	@mkdir -p $(@D)
	@echo "  ARM-CC  $<"
	$(Q)$(ARM_CC) $(ARM_CFLAGS) -I$(BLANK_DIR) -c $< -o $@

# Linked against libgcc alone, undefined symbols tolerated: shows what is still missing.
$(ARM_DIR)/blank-libgcc.elf: $(ARM_FW_OBJS) $(ARM_BLANK_OBJS) $(BLANK_DIR)/blank.ld
	@echo "  ARM-LD  $@ (libgcc only)"
	$(Q)$(ARM_CC) $(ARM_LDFLAGS) $(ARM_FW_OBJS) $(ARM_BLANK_OBJS) -lgcc \
	    -Wl,--unresolved-symbols=ignore-all -o $@

# The image: libgcc plus newlib (nano) for memcpy/memset.
$(ARM_DIR)/blank.elf: $(ARM_FW_OBJS) $(ARM_BLANK_OBJS) $(BLANK_DIR)/blank.ld
	@echo "  ARM-LD  $@"
	$(Q)$(ARM_CC) $(ARM_LDFLAGS) $(ARM_FW_OBJS) $(ARM_BLANK_OBJS) \
	    -Wl,--start-group -lgcc -lc_nano -Wl,--end-group -Wl,-Map=$(ARM_DIR)/blank.map -o $@

firmware-cross: $(ARM_DIR)/blank.elf $(ARM_DIR)/blank-libgcc.elf ## suite: the Cortex-M0 image links (no soft float; libgcc and mem* only)
	$(Q)ARM_NM=$(ARM_NM) ARM_CC=$(ARM_CC) HOST_CC=$(CC) scripts/check-firmware-cross.sh $(ARM_DIR) $(ARM_DIR)/blank-libgcc.elf \
	    $(ARM_DIR)/blank.elf $(ARM_DIR)/blank.map $(ARM_FW_OBJS) $(ARM_BLANK_OBJS)
	$(Q)$(ARM_SIZE) $(ARM_DIR)/blank.elf

# ---------------------------------------------------------------------------
# Suite firmware-stm32f0: the controller node's image for the STM32F042 (docs/porting.md):
# every firmware source plus firmware/port/stm32f0, -Os with link-time optimisation (the
# node fits the part's 32 KB only so; LM_GAIT_CATALOG_NO_SOURCES leaves the catalog's literature
# references out of its flash), the same checks as firmware-cross (no soft float;
# nothing undefined but mem*; only mem* from libc), a .bin/.hex for st-flash/OpenOCD, a map
# and the size report with the deepest stack from GCC's call graph of the link
# (scripts/stm32f0_size.py, the numbers in docs/porting.md).  The port's
# pure parts (STM32F0_PURE) are also linked into the unit tests, host and M0.
STM32F0_DIR     := firmware/port/stm32f0
STM32F0_BUILD   := $(BUILD)/stm32f0
STM32F0_SRCS    := $(sort $(wildcard $(STM32F0_DIR)/*.c))
STM32F0_HDRS    := $(wildcard $(STM32F0_DIR)/*.h)
STM32F0_PURE    := bxcan_config config_page
STM32F0_CFLAGS  := $(ARM_CFLAGS) -flto -ffat-lto-objects -fno-jump-tables \
                   -fmacro-prefix-map=firmware/src/= -DLM_GAIT_CATALOG_NO_SOURCES -I$(STM32F0_DIR)
STM32F0_FW_OBJS := $(patsubst firmware/src/%.c,$(STM32F0_BUILD)/obj/fw/%.o,$(FW_SRCS))
STM32F0_OBJS    := $(patsubst $(STM32F0_DIR)/%.c,$(STM32F0_BUILD)/obj/port/%.o,$(STM32F0_SRCS))
STM32F0_LDFLAGS := -mcpu=cortex-m0 -mthumb -Os -flto -nostdlib -nostartfiles -Wl,--gc-sections \
                   -T $(STM32F0_DIR)/stm32f042.ld
STM32F0_ELF     := $(STM32F0_BUILD)/locomata-ctrl.elf

$(STM32F0_BUILD)/obj/fw/%.o: firmware/src/%.c $(FW_HDRS)
	@mkdir -p $(@D)
	@echo "  ARM-CC  $< (stm32f0, LTO)"
	$(Q)$(ARM_CC) $(STM32F0_CFLAGS) -c $< -o $@

$(STM32F0_BUILD)/obj/port/%.o: $(STM32F0_DIR)/%.c $(FW_HDRS) $(STM32F0_HDRS)
	@mkdir -p $(@D)
	@echo "  ARM-CC  $< (stm32f0, LTO)"
	$(Q)$(ARM_CC) $(STM32F0_CFLAGS) -c $< -o $@

$(STM32F0_BUILD)/locomata-ctrl-libgcc.elf: $(STM32F0_FW_OBJS) $(STM32F0_OBJS) $(STM32F0_DIR)/stm32f042.ld
	@echo "  ARM-LD  $@ (libgcc only)"
	$(Q)$(ARM_CC) $(STM32F0_CFLAGS) $(STM32F0_LDFLAGS) $(STM32F0_FW_OBJS) $(STM32F0_OBJS) -lgcc \
	    -Wl,--unresolved-symbols=ignore-all -o $@

$(STM32F0_ELF): $(STM32F0_FW_OBJS) $(STM32F0_OBJS) $(STM32F0_DIR)/stm32f042.ld
	@echo "  ARM-LD  $@"
	$(Q)$(ARM_CC) $(STM32F0_CFLAGS) $(STM32F0_LDFLAGS) $(STM32F0_FW_OBJS) $(STM32F0_OBJS) \
	    -flto-partition=one -fcallgraph-info=su -dumpdir $(STM32F0_BUILD)/ \
	    -Wl,--start-group -lgcc -lc_nano -Wl,--end-group \
	    -Wl,-Map=$(STM32F0_BUILD)/locomata-ctrl.map -o $@

$(STM32F0_BUILD)/locomata-ctrl.bin: $(STM32F0_ELF)
	$(Q)$(ARM_OBJCOPY) -O binary $< $@

$(STM32F0_BUILD)/locomata-ctrl.hex: $(STM32F0_ELF)
	$(Q)$(ARM_OBJCOPY) -O ihex $< $@

STM32F0_OUTPUTS := $(STM32F0_ELF) $(STM32F0_BUILD)/locomata-ctrl-libgcc.elf \
                   $(STM32F0_BUILD)/locomata-ctrl.bin $(STM32F0_BUILD)/locomata-ctrl.hex
firmware-stm32f0: $(STM32F0_OUTPUTS) ## suite: the STM32F042 controller image (.elf .bin .hex, map, size and stack report)
	$(Q)ARM_NM=$(ARM_NM) ARM_CC=$(ARM_CC) HOST_CC=$(CC) scripts/check-firmware-cross.sh $(STM32F0_BUILD) \
	    $(STM32F0_BUILD)/locomata-ctrl-libgcc.elf $(STM32F0_ELF) $(STM32F0_BUILD)/locomata-ctrl.map \
	    $(STM32F0_FW_OBJS) $(STM32F0_OBJS)
	$(Q)$(PYTHON) scripts/stm32f0_size.py --callgraph $(STM32F0_BUILD)/ltrans0.ltrans.ci \
	    $(STM32F0_ELF) > $(STM32F0_BUILD)/size.md
	$(Q)$(PYTHON) scripts/stm32f0_size.py --callgraph $(STM32F0_BUILD)/ltrans0.ltrans.ci --json \
	    $(STM32F0_ELF) > $(STM32F0_BUILD)/size.json
	$(Q)cat $(STM32F0_BUILD)/size.md

# the pure parts (STM32F0_PURE, listed again in FW_TEST_OBJS and M0_OBJS) in the unit tests
# (host, ASan/UBSan) and on the emulated M0 ($(BUILD)/m0 = M0_DIR, defined below)
$(BUILD)/unit/stm32f0/%.o: $(STM32F0_DIR)/%.c $(FW_HDRS) $(STM32F0_HDRS)
	@mkdir -p $(@D)
	@echo "  CC      $< (test build)"
	$(Q)$(CC) $(TEST_CFLAGS) -c $< -o $@
$(BUILD)/m0/stm32f0/%.o: $(STM32F0_DIR)/%.c $(FW_HDRS) $(STM32F0_HDRS)
	@mkdir -p $(@D)
	$(Q)$(ARM_CC) $(M0_CFLAGS) -c $< -o $@
$(BUILD)/unit/test_stm32f0_%: TEST_CFLAGS += -I$(STM32F0_DIR)
$(BUILD)/m0/test_stm32f0_%.elf: M0_CFLAGS += -I$(STM32F0_DIR)

# ---------------------------------------------------------------------------
# Suite unit: one Unity binary per tests/unit/test_*.c under ASan + UBSan (the vectors
# headers come from the generators in scripts/).
$(BUILD)/gen/%_vectors.h: scripts/gen_%_vectors.py tests/vectors/%.json
	@mkdir -p $(@D)
	@echo "  GEN     $@"
	$(Q)$(PYTHON) $< tests/vectors/$*.json > $@.tmp && mv $@.tmp $@

$(BUILD)/unit/unity.o: $(UNITY_DIR)/.verified
	@mkdir -p $(@D)
	@echo "  CC      unity.c (test build)"
	$(Q)$(CC) $(CSTD) -O1 -g $(SAN) -DUNITY_INCLUDE_DOUBLE -c $(UNITY_DIR)/unity.c -o $@

$(BUILD)/unit/fw/%.o: firmware/src/%.c $(FW_HDRS)
	@mkdir -p $(@D)
	@echo "  CC      $< (test build)"
	$(Q)$(CC) $(TEST_CFLAGS) -c $< -o $@

$(BUILD)/unit/support/%.o: tests/support/%.c $(FW_HDRS) $(wildcard tests/support/*.h) $(UNITY_DIR)/.verified
	@mkdir -p $(@D)
	@echo "  CC      $< (test build)"
	$(Q)$(CC) $(TEST_CFLAGS) -c $< -o $@

$(BUILD)/unit/test_%: tests/unit/test_%.c $(FW_TEST_OBJS) $(BUILD)/unit/unity.o $(GEN_HDRS) $(wildcard tests/support/*.h)
	@mkdir -p $(@D)
	@echo "  LD      $@"
	$(Q)$(CC) $(TEST_CFLAGS) $< $(FW_TEST_OBJS) $(BUILD)/unit/unity.o -o $@

unit: $(TEST_BINS) ## suite: the Unity tests under ASan + UBSan
	@scripts/run-unity.sh $(TEST_BINS)

# ---------------------------------------------------------------------------
# Suite unit-m0: the same Unity tests built for the Cortex-M0 (-O1, the firmware's flags
# otherwise) and run on the emulated core (tests/m0/emulator.py, unicorn) by
# tests/m0/run_unity.py: 32-bit Thumb code, soft float, newlib-nano; Unity prints through
# tests/m0/m0_runtime.c.
M0_DIR       := $(BUILD)/m0
M0_BASE      := $(CSTD) -mcpu=cortex-m0 -mthumb -O1 -g -ffunction-sections -fdata-sections \
                $(FW_INC) -Itests/support -Itests/m0 -I$(UNITY_DIR) -I$(BUILD)/gen \
                -DUNITY_INCLUDE_DOUBLE '-DUNITY_OUTPUT_CHAR(a)=m0_putchar(a)' \
                '-DUNITY_OUTPUT_CHAR_HEADER_DECLARATION=m0_putchar(int)' -DLM_TEST_NO_FILES
M0_CFLAGS    := $(M0_BASE) $(WARN)
M0_OBJS      := $(patsubst firmware/src/%.c,$(M0_DIR)/fw/%.o,$(FW_SRCS)) \
                $(patsubst tests/support/%.c,$(M0_DIR)/support/%.o,$(SUPPORT_SRCS)) \
                $(M0_DIR)/m0_runtime.o $(M0_DIR)/unity.o \
                $(patsubst %,$(M0_DIR)/stm32f0/%.o,bxcan_config config_page)
M0_TEST_BINS := $(patsubst tests/unit/%.c,$(M0_DIR)/%.elf,$(TEST_SRCS))

$(M0_DIR)/unity.o: $(UNITY_DIR)/.verified
	@mkdir -p $(@D)
	@echo "  ARM-CC  unity.c (Cortex-M0 test build)"
	$(Q)$(ARM_CC) $(M0_BASE) -c $(UNITY_DIR)/unity.c -o $@

$(M0_DIR)/m0_runtime.o: tests/m0/m0_runtime.c tests/m0/m0_runtime.h
	@mkdir -p $(@D)
	$(Q)$(ARM_CC) $(M0_CFLAGS) -c $< -o $@

$(M0_DIR)/fw/%.o: firmware/src/%.c $(FW_HDRS)
	@mkdir -p $(@D)
	@echo "  ARM-CC  $< (Cortex-M0 test build)"
	$(Q)$(ARM_CC) $(M0_CFLAGS) -c $< -o $@

$(M0_DIR)/support/%.o: tests/support/%.c $(FW_HDRS) $(wildcard tests/support/*.h) \
                       $(UNITY_DIR)/.verified
	@mkdir -p $(@D)
	$(Q)$(ARM_CC) $(M0_CFLAGS) -c $< -o $@

$(M0_DIR)/test_%.elf: tests/unit/test_%.c $(M0_OBJS) $(GEN_HDRS) tests/m0/m0_emu.ld \
                      $(wildcard tests/support/*.h)
	@mkdir -p $(@D)
	@echo "  ARM-LD  $@"
	$(Q)$(ARM_CC) $(M0_CFLAGS) $< $(M0_OBJS) -nostartfiles --specs=nano.specs \
	    --specs=nosys.specs -Wl,--gc-sections -Ttests/m0/m0_emu.ld -Wl,--entry=m0_start \
	    -Wl,--start-group -lc_nano -lgcc -lnosys -Wl,--end-group -o $@

unit-m0: $(M0_TEST_BINS) venv ## suite: the Unity tests on the emulated Cortex-M0
	$(VENV)/bin/python -m tests.m0.run_unity $(M0_TEST_BINS)

# ---------------------------------------------------------------------------
# Suite unit-emu: the STM32F042 peripheral models of host_sim (host_sim/src/emu_*.c: bxCAN,
# RCC + FLASH ACR + GPIO, IWDG, SysTick; issue 16) against hand-written register sequences
# from RM0091 / PM0215, one Unity binary per tests/emu/test_*.c under ASan + UBSan.
EMU_DIR        := $(BUILD)/emu
EMU_MODEL_SRCS := $(sort $(wildcard host_sim/src/emu_bxcan.c host_sim/src/emu_rcc.c \
                  host_sim/src/emu_iwdg.c host_sim/src/emu_systick.c))
EMU_MODEL_OBJS := $(patsubst host_sim/src/%.c,$(EMU_DIR)/%.o,$(EMU_MODEL_SRCS))
EMU_TEST_SRCS  := $(sort $(wildcard tests/emu/test_*.c))
EMU_TEST_BINS  := $(patsubst tests/emu/%.c,$(EMU_DIR)/%,$(EMU_TEST_SRCS))
EMU_CFLAGS     := $(TEST_CFLAGS) -Ihost_sim/include

$(EMU_DIR)/emu_%.o: host_sim/src/emu_%.c host_sim/include/emu_periph.h $(FW_HDRS)
	@mkdir -p $(@D)
	@echo "  CC      $< (test build)"
	$(Q)$(CC) $(EMU_CFLAGS) -c $< -o $@

$(EMU_DIR)/test_%: tests/emu/test_%.c $(EMU_MODEL_OBJS) $(BUILD)/unit/unity.o \
                   host_sim/include/emu_periph.h
	@mkdir -p $(@D)
	@echo "  LD      $@"
	$(Q)$(CC) $(EMU_CFLAGS) $< $(EMU_MODEL_OBJS) $(BUILD)/unit/unity.o -o $@

.PHONY: unit-emu
unit-emu: $(EMU_TEST_BINS) ## suite: host_sim's STM32F042 peripheral models (Unity, ASan + UBSan)
	@scripts/run-unity.sh $(EMU_TEST_BINS)

# ---------------------------------------------------------------------------
# The closed-loop driver bench/bench_firmware.c (one firmware piece with the leg model), built
# for the host and for the emulated Cortex-M0: measured by bench-firmware, compared by
# firmware-m0.
BENCH_DIR := $(BUILD)/bench
BENCH_SUPPORT := tests/support/hal_fake.c tests/support/leg_model.c

$(BENCH_DIR)/bench_firmware: bench/bench_firmware.c $(FW_SRCS) $(BENCH_SUPPORT) $(FW_HDRS) \
                             $(wildcard tests/support/*.h)
	@mkdir -p $(@D)
	@echo "  CC      $@"
	$(Q)$(CC) $(CSTD) $(WARN) -O2 -g $(FW_INC) -Itests/support bench/bench_firmware.c \
	    $(FW_SRCS) $(BENCH_SUPPORT) -o $@

# The same driver for the Cortex-M0 (-Os, the firmware's flags), run on the emulated core.
$(BENCH_DIR)/bench_m0.elf: bench/bench_firmware.c tests/m0/m0_emu.ld $(FW_SRCS) \
                           $(BENCH_SUPPORT) $(FW_HDRS) $(wildcard tests/support/*.h)
	@mkdir -p $(@D)
	@echo "  ARM-CC  $@"
	$(Q)$(ARM_CC) $(ARM_CFLAGS) -DBENCH_M0 -Itests/support -g bench/bench_firmware.c \
	    $(FW_SRCS) $(BENCH_SUPPORT) -nostartfiles -Wl,--gc-sections -Ttests/m0/m0_emu.ld -Wl,--entry=bench_run \
	    -Wl,--start-group -lgcc -lc_nano -Wl,--end-group -o $@

# Suite firmware-m0 (tests/m0/check_targets.py): every piece, run for two gait cycles on the
# emulated Cortex-M0 and on the host, must give the same steps, events, faults and digest of
# every step's outputs (bit-identical behaviour on both targets).
firmware-m0: $(BENCH_DIR)/bench_firmware $(BENCH_DIR)/bench_m0.elf venv ## suite: same outputs on the Cortex-M0 and the host
	$(VENV)/bin/python -m tests.m0.check_targets $(BENCH_DIR)/bench_m0.elf $(BENCH_DIR)/bench_firmware

# ---------------------------------------------------------------------------
# Suites pytest, scanner-asan, lint: the Python package and the Python tools of tests/ and
# bench/.  tests/ is a package tree (tests/__init__.py): modules import one another by full name.
# The test files are spread over the machine's cores by pytest-xdist, a file's tests on one
# worker (so module fixtures run once); `make pytest PYTEST_JOBS=` runs them in one process.
# host_sim is built first: the tests that run it must not build it from two workers at once.
PYTEST_JOBS ?= -n auto --dist loadfile
pytest: venv sim ## suite: pytest (tests/python, host_sim tests and doc examples apart)
	@scripts/ensure-apt.sh $(APT_VIEW)
	$(VENV)/bin/python -m pytest -q $(PYTEST_JOBS) tests/python \
	    --ignore-glob='tests/python/test_host_sim*' --ignore=tests/python/test_docs.py

# Suite doc-examples: every command-line example in README.md and docs/*.md runs and prints
# what the docs show (tests/python/test_docs.py; regenerate with scripts/gen_docs.py).
doc-examples: sim firmware-stm32f0 venv ## suite: every CLI example in the docs prints what the docs show
	$(VENV)/bin/python -m pytest -q tests/python/test_docs.py

# The C candump scanner under ASan + UBSan, fuzzed against the numpy scanner.
scanner-asan: venv ## suite: the C candump scanner under ASan + UBSan, fuzzed
	@scripts/check-scanner-asan.sh $(VENV)/bin/python $(BUILD)/asan $(CSTD) $(WARN)

lint: venv ## suite: ruff (lint + format) over the Python, mypy over tools/locomata
	$(VENV)/bin/ruff check tools tests scripts bench
	$(VENV)/bin/ruff format --check tools tests scripts bench
	$(VENV)/bin/mypy --config-file tools/pyproject.toml tools/locomata

# ---------------------------------------------------------------------------
# The host simulator (docs/simulator.md): host_sim/src/*.c + the firmware's own
# objects ($(BUILD)/fw/*.o, the same code the firmware target builds), ODE and cJSON.
SIM_SRCS   := $(sort $(wildcard host_sim/src/*.c))
SIM_HDRS   := $(wildcard host_sim/include/*.h)
SIM_OBJS   := $(patsubst host_sim/src/%.c,$(BUILD)/host_sim/%.o,$(SIM_SRCS)) \
              $(BUILD)/host_sim/sim_machines_builtin.o
FW_OBJS    := $(patsubst firmware/src/%.c,$(BUILD)/fw/%.o,$(FW_SRCS))
# The emulated MCU (host_sim/src/emu_mcu.c, --controller-image) links unicorn's and capstone's
# C libraries from the pinned PyPI wheels in $(VENV) (tools/requirements.lock: the same core as
# tests/m0/emulator.py), by rpath, and libelf (Debian's libelf-dev) to read the image.  The
# paths are computed when used (the venv may not exist when make starts).
SIM_SITE    = $(abspath $(firstword $(shell ls -d $(VENV)/lib/python3*/site-packages 2>/dev/null)))
SIM_EMU_INC = -isystem $(SIM_SITE)/unicorn/include -isystem $(SIM_SITE)/capstone/include -I$(BUILD)/gen
SIM_CFLAGS  = $(CSTD) $(WARN) -O2 -g -Ihost_sim/include $(FW_INC) $(SIM_EMU_INC)
SIM_LIBS    = -lode -lcjson -lm -lelf \
              -L$(SIM_SITE)/unicorn/lib -l:libunicorn.so.2 -Wl,-rpath,$(SIM_SITE)/unicorn/lib \
              -L$(SIM_SITE)/capstone/lib -lcapstone -Wl,-rpath,$(abspath $(BUILD)/emu-lib)
# The capstone wheel ships libcapstone.so whose SONAME is libcapstone.so.5: the loader finds it
# under that name through a link in $(BUILD)/emu-lib (the rpath above).
SIM_CS_LINK := $(BUILD)/emu-lib/libcapstone.so.5
$(SIM_CS_LINK): $(VENV_STAMP)
	@mkdir -p $(@D)
	$(Q)ln -sf $(SIM_SITE)/capstone/lib/libcapstone.so $@
# The Cortex-M0 timings of tests/m0/emulator.py as a C table (one table, written once).
$(BUILD)/gen/emu_m0_cycles.h: scripts/gen_m0_cycles.py tests/m0/emulator.py $(VENV_STAMP)
	@mkdir -p $(@D)
	$(Q)$(VENV)/bin/python scripts/gen_m0_cycles.py $@
$(BUILD)/host_sim/emu_mcu.o: $(BUILD)/gen/emu_m0_cycles.h
# the include and library paths come from the venv: it exists before anything compiles (-j)
$(SIM_OBJS) $(BUILD)/host_sim/emu_run: | $(VENV_STAMP)

# (a temporary file of this shell's own: pytest-xdist's workers run `make sim` together)
sim: venv sim-deps $(BUILD)/host_sim/host_sim ## build host_sim/host_sim
	@cp $(BUILD)/host_sim/host_sim host_sim/host_sim.tmp.$$$$ && \
	    mv -f host_sim/host_sim.tmp.$$$$ host_sim/host_sim
sim-deps: ## the Debian packages host_sim needs
	@scripts/ensure-apt.sh $(APT_HOST) $(APT_SIM)
$(BUILD)/host_sim/%.o: host_sim/src/%.c $(SIM_HDRS) $(FW_HDRS)
	@mkdir -p $(@D)
	@echo "  CC      $<"
	$(Q)$(CC) $(SIM_CFLAGS) -c $< -o $@
# The built-in machine descriptions (machines/NAME.json, --machine NAME) built into the binary
# as bytes, so that host_sim runs from any directory; --machine FILE reads another at run time.
SIM_MACHINES := quadruped hexapod
$(BUILD)/gen/sim_machines_builtin.c: $(patsubst %,machines/%.json,$(SIM_MACHINES)) Makefile
	@mkdir -p $(@D)
	$(Q){ echo '/* generated from machines/NAME.json by the Makefile: do not edit */'; \
	  echo '#include <stddef.h>'; \
	  for m in $(SIM_MACHINES); do \
	    echo "extern const unsigned char sim_machine_$${m}_json[];"; \
	    echo "extern const size_t sim_machine_$${m}_json_len;"; \
	    echo "const unsigned char sim_machine_$${m}_json[] = {"; \
	    od -An -v -tx1 machines/$$m.json | sed -e 's/ *\([0-9a-f][0-9a-f]\)/0x\1,/g'; \
	    echo '};'; \
	    echo "const size_t sim_machine_$${m}_json_len = sizeof sim_machine_$${m}_json;"; \
	  done; \
	} > $@.tmp && mv $@.tmp $@
$(BUILD)/host_sim/sim_machines_builtin.o: $(BUILD)/gen/sim_machines_builtin.c
	@mkdir -p $(@D)
	@echo "  CC      $<"
	$(Q)$(CC) $(SIM_CFLAGS) -c $< -o $@
$(BUILD)/host_sim/host_sim: $(SIM_OBJS) $(FW_OBJS) $(SIM_CS_LINK)
	@echo "  LD      $@"
	$(Q)$(CC) $(SIM_OBJS) $(FW_OBJS) $(SIM_LIBS) -o $@
# emu_run: the emulated MCU by itself (tests/emu/emu_run.c), the driver of
# tests/python/test_emu_core.py (hand-assembled snippets, the cycle model against Python's).
EMU_OBJS := $(patsubst host_sim/src/%.c,$(BUILD)/host_sim/%.o,$(wildcard host_sim/src/emu_*.c))
$(BUILD)/host_sim/emu_run: tests/emu/emu_run.c $(EMU_OBJS) $(SIM_HDRS) $(SIM_CS_LINK)
	@echo "  LD      $@"
	$(Q)$(CC) $(SIM_CFLAGS) tests/emu/emu_run.c $(EMU_OBJS) $(SIM_LIBS) -o $@
# The same under ASan + UBSan (the project's rule for C under test): the driver the tests run.
EMU_SAN := -O1 -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
$(BUILD)/host_sim/emu_run_asan: tests/emu/emu_run.c $(wildcard host_sim/src/emu_*.c) $(SIM_HDRS) \
        $(BUILD)/gen/emu_m0_cycles.h $(SIM_CS_LINK) | $(VENV_STAMP)
	@echo "  LD      $@ (ASan + UBSan)"
	$(Q)$(CC) $(SIM_CFLAGS) $(EMU_SAN) tests/emu/emu_run.c $(wildcard host_sim/src/emu_*.c) \
	    $(SIM_LIBS) -o $@
emu-run: venv sim-deps $(BUILD)/host_sim/emu_run $(BUILD)/host_sim/emu_run_asan ## build the emulated MCU's test driver (plain and ASan + UBSan)

# Suite e2e: run host_sim and check that it walks (tests/python/test_host_sim*.py).
e2e: sim emu-run firmware-stm32f0 venv ## suite: host_sim walks, end to end (the STM32F042 image too)
	$(VENV)/bin/python -m pytest -q $(PYTEST_JOBS) tests/python/test_host_sim*.py

# ---------------------------------------------------------------------------
# Suite test-vcan: real SocketCAN in a throwaway qemu VM (Debian kernel with vcan), see
# docs/vcan.md.  Host half in tests/vcan/host/ (builds and boots the VM, checks the results),
# guest half in tests/vcan/guest/ (the scenarios).  The kernel, its modules and the initramfs
# are cached under $(BUILD)/vm/.
test-vcan: venv sim ## suite: real SocketCAN in a qemu VM (about 1.5 min)
	@scripts/ensure-apt.sh $(APT_CAN)
	@VMDIR=$(BUILD)/vm tests/vcan/host/test-vcan.sh

# ---------------------------------------------------------------------------
# Fuzzing (docs/fuzzing.md): libFuzzer harnesses tests/fuzz/c/fuzz_NAME.c, built with Debian's
# clang under ASan + UBSan (every report aborts), the firmware, host_sim's gait-file reader
# and the candump scanner compiled into them with coverage instrumentation.  Seed corpora in
# tests/fuzz/corpus/NAME/ (scripts/gen_fuzz_seeds.py), crash reproducers kept as regression
# inputs in tests/fuzz/regress/NAME/.  `make fuzz` runs each harness FUZZ_SECONDS (default 60)
# on a working copy of its corpus under $(BUILD)/fuzz/; suite fuzz-short replays the seeds and
# the regression inputs and makes a fixed number of runs of each (FUZZ_SHORT_RUNS_NAME).
FUZZ_CC      := clang
FUZZ_DIR     := $(BUILD)/fuzz
# Two build flavours of every harness (docs/fuzzing.md, "Build flavours"):
#   asan  $(FUZZ_DIR)/fuzz_NAME       ASan + UBSan (+ LeakSanitizer), -O1: fuzz-short (make test)
#                                      and make fuzz by default;
#   fast  $(FUZZ_DIR)/fast/fuzz_NAME  UBSan only (+ LeakSanitizer for the gait-file reader, the
#                                      one harness whose code under test allocates), -O2: the
#                                      throughput build for long runs, make fuzz FUZZ_FLAVOUR=fast.
# Both keep every check of the harness (the invariants are plain code); what the fast one
# gives up is AddressSanitizer's detection of out-of-bounds and use-after-free accesses.
FUZZ_FLAVOUR ?= asan
FUZZ_SAN_asan := -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
FUZZ_OPT_asan := -O1
FUZZ_SAN_fast := -fsanitize=undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
FUZZ_OPT_fast := -O2 -DFUZZ_FAST
FUZZ_BASE_CFLAGS := $(CSTD) $(WARN) -Wfloat-equal -g -fsanitize=fuzzer-no-link \
                $(FW_INC) -Itests/fuzz/c -Itests/support
# The two node harnesses are built without comparison tracing (trace-cmp): it made a node step
# four times slower, and their inputs are decoded field by field anyway, so the fuzzer needs
# no help guessing compared values.  Edge coverage, ASan and UBSan are the same.
FUZZ_NOCMP   := -fno-sanitize-coverage=trace-cmp
FUZZ_NAMES   := can_codec ctrlnode legnode gaitfile candump
FUZZ_BINS    := $(patsubst %,$(FUZZ_DIR)/fuzz_%,$(FUZZ_NAMES))
FUZZ_FAST_BINS := $(patsubst %,$(FUZZ_DIR)/fast/fuzz_%,$(FUZZ_NAMES))
# FUZZ_SECONDS (default 60, or no time limit when FUZZ_RUNS is given) and FUZZ_RUNS (the
# number of executions of each harness) are read by scripts/run-fuzz.sh.
FUZZ_SECONDS ?=
FUZZ_RUNS    ?=
# The interpreter that embeds the candump scanner: the one .venv is made from.
PY_CONFIG    ?= $(PYTHON)-config

fuzz-deps: ## the Debian packages the fuzzers need (clang, libFuzzer)
	@scripts/ensure-apt.sh $(APT_HOST) $(APT_SIM) $(APT_FUZZ)

# FUZZ_FLAVOUR_RULES(flavour, binary directory): objects and harnesses of one flavour.
# DIR/cmp/...: with comparison tracing; DIR/nocmp/...: without.
define FUZZ_OBJ_RULES
$(2)/$(3)/fw/%.o: firmware/src/%.c $(FW_HDRS) | fuzz-deps
	@mkdir -p $$(@D)
	@echo "  FUZZ-CC $$< ($(1), $(3))"
	$(Q)$(FUZZ_CC) $(FUZZ_BASE_CFLAGS) $(FUZZ_OPT_$(1)) $(FUZZ_SAN_$(1)) $(4) -c $$< -o $$@
$(2)/$(3)/support/%.o: tests/fuzz/c/%.c tests/fuzz/c/fuzz_support.h $(FW_HDRS) | fuzz-deps
	@mkdir -p $$(@D)
	@echo "  FUZZ-CC $$< ($(1), $(3))"
	$(Q)$(FUZZ_CC) $(FUZZ_BASE_CFLAGS) $(FUZZ_OPT_$(1)) $(FUZZ_SAN_$(1)) $(4) -c $$< -o $$@
endef
define FUZZ_FLAVOUR_RULES
$(eval $(call FUZZ_OBJ_RULES,$(1),$(2),cmp,))
$(eval $(call FUZZ_OBJ_RULES,$(1),$(2),nocmp,$(FUZZ_NOCMP)))
$(2)/nocmp/leg_model.o: tests/support/leg_model.c tests/support/leg_model.h $(FW_HDRS) | fuzz-deps
	@mkdir -p $$(@D)
	@echo "  FUZZ-CC $$< ($(1))"
	$(Q)$(FUZZ_CC) $(FUZZ_BASE_CFLAGS) $(FUZZ_OPT_$(1)) $(FUZZ_SAN_$(1)) $(FUZZ_NOCMP) -c $$< -o $$@
# host_sim's gait-file parser and the JSON-file reader it uses (sim_jsonfile.c).
$(2)/cmp/sim_%.o: host_sim/src/sim_%.c $(SIM_HDRS) $(FW_HDRS) | fuzz-deps
	@mkdir -p $$(@D)
	@echo "  FUZZ-CC $$< ($(1))"
	$(Q)$(FUZZ_CC) $(FUZZ_BASE_CFLAGS) $(FUZZ_OPT_$(1)) $(FUZZ_SAN_$(1)) -Ihost_sim/include -c $$< -o $$@

$(2)/fuzz_can_codec: tests/fuzz/c/fuzz_can_codec.c $(2)/cmp/support/fuzz_support.o \
        $(patsubst firmware/src/%.c,$(2)/cmp/fw/%.o,$(FW_SRCS))
	@echo "  FUZZ-LD $$@"
	$(Q)$(FUZZ_CC) $(FUZZ_BASE_CFLAGS) $(FUZZ_OPT_$(1)) $(FUZZ_SAN_$(1)) $$^ \
	    $(FUZZ_SAN_$(1)) -fsanitize=fuzzer -o $$@

$(2)/fuzz_ctrlnode: tests/fuzz/c/fuzz_ctrlnode.c $(2)/nocmp/support/fuzz_support.o \
        $(patsubst firmware/src/%.c,$(2)/nocmp/fw/%.o,$(FW_SRCS)) $(2)/nocmp/leg_model.o
	@echo "  FUZZ-LD $$@"
	$(Q)$(FUZZ_CC) $(FUZZ_BASE_CFLAGS) $(FUZZ_OPT_$(1)) $(FUZZ_SAN_$(1)) $(FUZZ_NOCMP) $$^ \
	    $(FUZZ_SAN_$(1)) -fsanitize=fuzzer -lm -o $$@

$(2)/fuzz_legnode: tests/fuzz/c/fuzz_legnode.c $(2)/nocmp/support/fuzz_support.o \
        $(patsubst firmware/src/%.c,$(2)/nocmp/fw/%.o,$(FW_SRCS))
	@echo "  FUZZ-LD $$@"
	$(Q)$(FUZZ_CC) $(FUZZ_BASE_CFLAGS) $(FUZZ_OPT_$(1)) $(FUZZ_SAN_$(1)) $(FUZZ_NOCMP) $$^ \
	    $(FUZZ_SAN_$(1)) -fsanitize=fuzzer -o $$@

$(2)/fuzz_gaitfile: tests/fuzz/c/fuzz_gaitfile.c $(2)/cmp/support/fuzz_support.o \
        $(patsubst firmware/src/%.c,$(2)/cmp/fw/%.o,$(FW_SRCS)) \
        $(2)/cmp/sim_gaitfile.o $(2)/cmp/sim_jsonfile.o
	@echo "  FUZZ-LD $$@"
	$(Q)$(FUZZ_CC) $(FUZZ_BASE_CFLAGS) $(FUZZ_OPT_$(1)) $(FUZZ_SAN_$(1)) -Ihost_sim/include $$^ \
	    $(FUZZ_SAN_$(1)) -fsanitize=fuzzer -lcjson -lm -o $$@

# The scanner's own source is compiled into the harness (#include), unchanged, and driven
# through an embedded interpreter exactly as locomata.readers.candump calls it.
$(2)/fuzz_candump: tests/fuzz/c/fuzz_candump.c tools/locomata/_candump.c $(2)/cmp/support/fuzz_support.o
	@echo "  FUZZ-LD $$@"
	$(Q)$(FUZZ_CC) $(FUZZ_BASE_CFLAGS) $(FUZZ_OPT_$(1)) $(FUZZ_SAN_$(1)) -Itools/locomata \
	    $$(patsubst -I%,-isystem %,$$(shell $(PY_CONFIG) --includes)) $$< \
	    $(2)/cmp/support/fuzz_support.o $(FUZZ_SAN_$(1)) -fsanitize=fuzzer \
	    $$(shell $(PY_CONFIG) --embed --ldflags) -o $$@
endef
$(eval $(call FUZZ_FLAVOUR_RULES,asan,$(FUZZ_DIR)))
$(eval $(call FUZZ_FLAVOUR_RULES,fast,$(FUZZ_DIR)/fast))

fuzz-build: $(FUZZ_BINS) ## build the libFuzzer harnesses (tests/fuzz/c/; ASan + UBSan)

fuzz-build-fast: $(FUZZ_FAST_BINS) ## build the throughput flavour of the harnesses (UBSan, -O2)

fuzz: $(if $(filter fast,$(FUZZ_FLAVOUR)),fuzz-build-fast,fuzz-build) ## run each fuzzer FUZZ_SECONDS s (default 60) or FUZZ_RUNS executions; FUZZ=NAME for one, FUZZ_FLAVOUR=fast
	@FUZZ_SECONDS=$(FUZZ_SECONDS) FUZZ_RUNS=$(FUZZ_RUNS) FUZZ_FLAVOUR=$(FUZZ_FLAVOUR) \
	    scripts/run-fuzz.sh long $(FUZZ_DIR) $(or $(FUZZ),$(FUZZ_NAMES))

fuzz-short: fuzz-build ## suite: each fuzzer replays its seeds and regression inputs, then a fixed number of runs
	@scripts/run-fuzz.sh short $(FUZZ_DIR) $(FUZZ_NAMES)
	@tests/fuzz/check-options.sh $(FUZZ_DIR)

# ---------------------------------------------------------------------------
# Benchmarks (bench/; measurements, not tests: nothing fails on a slow machine).
bench: bench-firmware bench-analyze bench-sim bench-step bench-runs bench-mujoco bench-sweep bench-image ## all eight benchmarks below

# bench-firmware: callgrind instruction counts of one step of each controller, the application
# and a leg node, at two run lengths, the Cortex-M0 RAM/code sizes, and Cortex-M0 cycle counts
# of the same steps (emulated, the core's instruction timings) (docs/firmware.md,
# "Measurements").
bench-firmware: $(BENCH_DIR)/bench_firmware $(ARM_DIR)/blank.elf $(BENCH_DIR)/bench_m0.elf venv ## instructions, cycles, sizes of the firmware's steps
	$(Q)ARM_SIZE=$(ARM_SIZE) bench/firmware.sh $(BENCH_DIR)/bench_firmware $(ARM_DIR) \
	    $(BENCH_DIR)/firmware.md
	$(Q)$(VENV)/bin/python -m bench.m0 $(BENCH_DIR)/bench_m0.elf \
	    --markdown $(BENCH_DIR)/firmware-m0.md

# bench-image: the controller node's STM32F042 image in the closed loop (host_sim
# --controller-image) for every controller and three gait changes, 30 s of walking each (90 s
# for the hexapod's two changes): cycles per step, the worst interrupt latency, overruns, the
# emulation's speed; then every machine x catalog gait x controller, 10 s each, its log against
# the host build's; the tables in docs/simulator.md and docs/porting.md (bench/image.py).
# About two minutes.
BENCH_IMAGE_ARGS ?= --duration 30
bench-image: sim firmware-stm32f0 venv ## the STM32F042 image in the closed loop: cycles per step, IRQ latency
	@mkdir -p $(BENCH_DIR)
	$(VENV)/bin/python -m bench.image --image $(BUILD)/stm32f0/locomata-ctrl.elf \
	    --host-sim host_sim/host_sim $(BENCH_IMAGE_ARGS) --markdown $(BENCH_DIR)/image.md \
	    --doc docs/simulator.md --doc docs/porting.md

# bench-analyze: `locomata analyze` on a generated 1,000,000-frame candump log against merely
# reading it with python-can's LogReader (docs/tools.md, "Speed").
bench-analyze: venv ## locomata analyze on a 1,000,000-frame log
	$(VENV)/bin/python -m bench.analyze --out $(BENCH_DIR)/crawl-1M.log

# bench-sim: host_sim's real-time factor, time shares, and accuracy against a 0.5 ms step
# (docs/simulator.md).
bench-sim: sim ## host_sim real-time factor and step accuracy
	@bench/sim.sh

# bench-step: the default step and solver against the yardsticks of issue 12, in one run: every
# walking cell of the walk map at the defaults, at the old default (--step 0.004 --iterations 0
# --control-period 0.004: speed) and at a 0.5 ms direct-solver step (accuracy); the bounds and
# the CPU-time speed-up (docs/simulator.md "Solver, step and speed").  About 10 minutes.
BENCH_STEP_ARGS ?= --repeat 3
bench-step: sim venv ## the default step against the old default and the 0.5 ms reference
	@mkdir -p $(BENCH_DIR)
	$(VENV)/bin/python bench/step_accuracy.py $(BENCH_STEP_ARGS) --markdown $(BENCH_DIR)/step-accuracy.md \
	    --doc docs/simulator.md

# bench-runs: the cost of one short run end to end (process start, setup, model build, settle,
# 10 s walking, exit), 50 runs of each machine: runs per CPU-second and per second with two
# processes, for planning studies (bench/runs.py; docs/simulator.md "Runs per CPU-second").
bench-runs: sim venv ## host_sim runs per CPU-second (studies' sizes)
	$(VENV)/bin/python -m bench.runs

# bench-sweep: locomata sweep's throughput through a real dask scheduler with one worker and with
# two, alternated three times (bench/sweep_throughput.py; docs/studies.md "Throughput").  About 4 minutes.
BENCH_SWEEP_ARGS ?=
bench-sweep: sim venv ## locomata sweep: runs per second with 1 and 2 dask workers
	@mkdir -p $(BENCH_DIR)
	$(VENV)/bin/python -m bench.sweep_throughput $(BENCH_SWEEP_ARGS) \
	    --markdown $(BENCH_DIR)/sweep-throughput.md --json $(BENCH_DIR)/sweep-throughput.json

# bench-mujoco: the same machine in MuJoCo (bench/mujoco/), stepped with the leg commands of a
# host_sim run the way --bench replays them to bare ODE: time per simulated second of each and
# the distance each replay walks, quadruped and hexapod (docs/simulator.md, "MuJoCo side by
# side").  The pinned wheel goes into its own venv, $(MJ_VENV): the simulator never links or
# imports MuJoCo and no suite of make test needs it.
MJ_VENV := $(BUILD)/mujoco-venv
$(MJ_VENV)/.installed: bench/mujoco/requirements.lock
	@scripts/ensure-apt.sh python3-venv
	@test -x $(MJ_VENV)/bin/python || $(PYTHON) -m venv $(MJ_VENV)
	$(MJ_VENV)/bin/python -m pip install --quiet --disable-pip-version-check -r $<
	@touch $@
bench-mujoco: sim $(MJ_VENV)/.installed ## MuJoCo side by side: the replay's cost and distance against bare ODE
	$(MJ_VENV)/bin/python -m bench.mujoco.run --machine quadruped --machine hexapod \
	    --markdown $(BENCH_DIR)/mujoco.md --json $(BENCH_DIR)/mujoco.json

# study-rates: a study, not a test (pytest runs its first 2 profiles, tests/python/test_rate_study.py):
# locomata sweep runs studies/rate_claim.toml (9,000 host_sim runs; resumes an interrupted
# sweep), then bench/rate_study.py writes its table into docs/studies.md ("The rate study") and
# its figure docs/img/rate_claim.png.  About 36 minutes on 2 cores.
STUDY_RATES_DIR ?= $(BUILD)/study-rates
study-rates: sim venv ## the paper's "regardless of the rate" claim: 1,000 rate profiles x 9 cells, docs/studies.md
	$(VENV)/bin/locomata sweep studies/rate_claim.toml -o $(STUDY_RATES_DIR)
	$(VENV)/bin/python bench/rate_study.py $(STUDY_RATES_DIR) --doc docs/studies.md \
	    --figure docs/img/rate_claim.png --check-async

# fault-sweep: a study, not a test (not in make test; e2e runs a sample): bench/fault_sweep.py
# runs host_sim --inject for every stuck sensed input x value x leg and the other injection
# kinds under each controller, in parallel processes, on the crawl (quadruped) and on the
# hexapod ripple, and writes the tables (docs/safety.md).  About 3 + 12 minutes on 2 cores.
fault-sweep: sim venv ## host_sim --inject over every single fault on the crawl and the hexapod ripple: build/fault-sweep{,-hexapod}.md, .json
	$(VENV)/bin/python bench/fault_sweep.py --markdown $(BUILD)/fault-sweep.md \
	    --json $(BUILD)/fault-sweep.json
	$(VENV)/bin/python bench/fault_sweep.py --machine hexapod \
	    --markdown $(BUILD)/fault-sweep-hexapod.md --json $(BUILD)/fault-sweep-hexapod.json

# walk-map: a study, not a test (suite pytest checks a few of its cells against the doc):
# bench/walk_map.py runs every machine x catalog gait x controller and rewrites the map of what
# walks in docs/simulator.md ("What walks"), with build/walk-map.md and .json.  About 2 minutes.
walk-map: sim venv ## every machine x catalog gait x controller: docs/simulator.md "What walks"
	$(VENV)/bin/python bench/walk_map.py --markdown $(BUILD)/walk-map.md \
	    --json $(BUILD)/walk-map.json --doc docs/simulator.md

# readme-gifs: pictures, not a test (not in make test): the README's two GIFs, rendered by
# `locomata view` from host_sim recordings (docs/view.md): the crawl on the quadruped at
# tau = 4 s and the tripod on the hexapod at tau = 5 s, 10 s of walking each, 8 frames/s at
# 400x300 (about 0.5 MB each).  About 10 s of CPU each.
README_GIF_DIR := $(BUILD)/readme-gifs
README_GIF_VIEW := --fps 8 --size 400x300 --no-progress
readme-gifs: sim venv ## the README's GIFs: docs/img/walk-crawl.gif, docs/img/walk-tripod.gif (host_sim --record, locomata view)
	@scripts/ensure-apt.sh $(APT_VIEW)
	@mkdir -p $(README_GIF_DIR)
	./host_sim/host_sim --gait crawl --cycle-time 4 --duration 10 \
	    --record $(README_GIF_DIR)/crawl.jsonl > $(README_GIF_DIR)/crawl.txt
	$(VENV)/bin/locomata view $(README_GIF_DIR)/crawl.jsonl -o docs/img/walk-crawl.gif $(README_GIF_VIEW)
	./host_sim/host_sim --machine hexapod --gait hexapod_tripod --cycle-time 5 --duration 10 \
	    --record $(README_GIF_DIR)/tripod.jsonl > $(README_GIF_DIR)/tripod.txt
	$(VENV)/bin/locomata view $(README_GIF_DIR)/tripod.jsonl -o docs/img/walk-tripod.gif $(README_GIF_VIEW)

# ---------------------------------------------------------------------------
# The one test command: every suite runs even if an earlier one fails, then a
# summary; the exit status is non-zero if any suite failed.
# (docs/building.md, "Test suites", says what each checks and how long it takes.)
TEST_SUITES := firmware firmware-cross firmware-stm32f0 firmware-m0 unit unit-m0 unit-emu pytest scanner-asan fuzz-short lint \
               test-vcan e2e \
               doc-examples

test: deps ## every suite of TEST_SUITES, then a summary (docs/building.md)
	@scripts/run-suites.sh $(TEST_SUITES)

clean: ## remove build/ and host_sim/host_sim
	rm -rf $(BUILD) host_sim/host_sim

distclean: clean ## also .venv and the compiled scanner
	rm -rf $(VENV) tools/build tools/locomata/_candump.*.so
