# ATmega128 fuzzy obstacle-avoidance robot: firmware, host tools, simulator and tests.
#
#   make             firmware (build/avr/robot.elf/.hex, prints flash/RAM use) and host tools
#   make demo        builds all, drives the simulated robot across DEMO_WORLD (worlds/demo.world):
#                    build/demo.svg, demo.html (replay page), demo.csv, demo-uart.log
#   make test        every host and simavr test; ends with "N passed, N failed"
#   make bench       benchmark figures as key=value lines (make bench-fuzzy: the engine alone)
#   make fuzz        libFuzzer + ASan/UBSan on the parsers and the engine (FUZZ_SECONDS=60 each)
#   make debug       the demo world with the firmware under avr-gdb (GDB_PORT=1234)
#   make flash       program a board with avrdude (PROGRAMMER=usbasp|urclock|..., PORT=)
#   make fuses       write the fuses (16 MHz crystal, JTAG off, brown-out on; BOOTLOADER=urboot)
#   make eeprom      build/avr/robot.eep, the built-in settings (make flash-eeprom writes it)
#   make calibrate   the simulated robot calibrated as a builder would (ROBOT_SEED=1 PROFILE=real):
#                    build/calib/robot-SEED-PROFILE.eep, its figures in .txt beside it
#   make size        flash and RAM use of the firmware
#   make format      rewrites the C sources and headers to .clang-format (make test checks it)
#   make clean       removes BUILD (build/)
#   make help        this list
#   BOARD=mega2560   any of these for an Arduino Mega 2560 instead (build/mega2560/); make test
#                    covers both boards
#
# Source layout conventions (the rules below find files by them; no list to edit):
#   src/<module>/*.c       portable logic, built for the AVR and for the host
#   src/<module>/*_avr.c   hardware drivers, AVR only
#   src/<module>/*.S       assembly (through the C preprocessor), AVR only (name it *_avr.S)
#   firmware/*.c           the robot's main program (AVR only)
#   tools/*.c              host command-line tools -> build/host/<name>
#   tools/lib/*.c          host-only helpers of the tools (fuzzy file formats, plots) ->
#                          build/host/libtools.a, linked into every tool, host test and fuzzer
#   sim/**/*.c             simulator library; sim/robotsim.c is its main -> build/sim/robotsim
#   sim/tools/*.c          simulator-side tools (e.g. worldgen) -> build/sim/<name>
#   test/host/test_*.c     host unit tests -> build/host/test_*
#   test/lib/*.c           shared by every test: testlib, the simavr harnesses' helpers
#                          -> build/host/libtest.a (with test/host's fixtures)
#   test/sim/<name>/       simavr tests: harness*.c -> build/sim/test_<name>; optional fw*.c ->
#                          build/avr/test_<name>.elf (a test firmware). Without fw*.c the
#                          harness runs the real firmware build/avr/robot.elf.
#   test/fuzz/fuzz_*.c     libFuzzer targets (clang) -> build/fuzz/fuzz_*, seeds in
#                          test/fuzz/corpus/<name>/; make test runs each for FUZZ_TEST_SECONDS.

# BOARD: the board built for (include/board/BOARD.h): atmega128 (the robot's own board) or
# mega2560 (an Arduino Mega 2560). The MCU, avrdude's part, the programmer's defaults and the
# build directory follow from it; both boards' builds coexist (build/, build/mega2560/).
BOARDS     := atmega128 mega2560
BOARD      ?= atmega128
ifeq ($(filter $(BOARD),$(BOARDS)),)
$(error BOARD=$(BOARD) is not a board of this project: use one of $(BOARDS))
endif
comma := ,
BOARD_MCU_atmega128   := atmega128
BOARD_MCU_mega2560    := atmega2560
BOARD_PART_atmega128  := m128
BOARD_PART_mega2560   := m2560
BOARD_BUILD_atmega128 := build
BOARD_BUILD_mega2560  := build/mega2560
# The host build (simulator, harnesses) reads the same board header: this picks it.
BOARD_HOST_DEFINE_mega2560 := -DBOARD_MEGA2560
MCU        := $(BOARD_MCU_$(BOARD))
F_CPU      ?= 16000000
# avrdude: an ISP programmer on PDI/PDO (usbasp, avrisp2, stk500v2 PORT=/dev/ttyACM0, ...),
# or MegaCore's urboot serial bootloader: PROGRAMMER=urclock PORT=/dev/ttyUSB0 (BAUD=).
# BITCLOCK (avrdude -B, us): a factory-new chip runs at 1 MHz until `make fuses`; usbasp and
# the like then need BITCLOCK=10 or slower.
# The Arduino Mega 2560 is programmed through its stk500v2 bootloader over USB:
# PROGRAMMER=wiring PORT=/dev/ttyACM0 at 115200 baud, without chip erase (-D).
PROGRAMMER ?= $(if $(filter mega2560,$(BOARD)),wiring,usbasp)
PORT       ?= $(if $(filter wiring,$(PROGRAMMER)),/dev/ttyACM0,usb)
BAUD       ?= $(if $(filter wiring,$(PROGRAMMER)),115200)
BITCLOCK   ?=
# BOOTLOADER=urboot: the chip carries urboot (burnt once over ISP), whose fuses reserve the
# smallest boot section (512 words) and start there; empty: reset starts the application.
BOOTLOADER ?=
# Fuses: 16 MHz external crystal, slow rising power, JTAG off, SPI programming on, EEPROM
# kept through a chip erase (the settings survive reflashing), brown-out detection at 4.0 V,
# ATmega103 compatibility off, watchdog under software control. Each bit is explained in
# README.md ("Fuses").
# The Arduino Mega 2560 (over ISP only: its bootloader cannot write fuses): the Arduino's own
# fuses (16 MHz crystal, JTAG off, 4096-word boot section holding the stk500v2 bootloader,
# reset into it) with the EEPROM kept through a chip erase and brown-out at 4.3 V (the
# level nearest the ATmega128's 4.0 V).
ifeq ($(BOARD),mega2560)
LFUSE      ?= 0xFF
HFUSE      ?= 0xD0
EFUSE      ?= 0xFC
else
LFUSE      ?= 0x3F
HFUSE      ?= $(if $(filter urboot,$(BOOTLOADER)),0xC6,0xC1)
EFUSE      ?= 0xFF
endif

# FUZZY_SYSTEM=path/to/file.fll|.fis|.fcl: the firmware (robot.elf, robot_apf.elf) with that
# fuzzy controller in place of the paper's tables, compiled by fuzzy_tool import --firmware
# (refused with file:line when the engine cannot run it exactly; fuzzy_init() checks it again
# at boot), built apart in build/fuzzy-NAME. Tests keep testing the paper's tables.
FUZZY_SYSTEM ?=
BUILD   ?= $(BOARD_BUILD_$(BOARD))$(if $(FUZZY_SYSTEM),/fuzzy-$(basename $(notdir $(FUZZY_SYSTEM))))
# ONLY="word ..." builds and tests just the sources whose path contains one of the words
# (plus the core: fuzzy, sys, math, simboard, drive_rig, testlib, the simulator's parts, world and physics), e.g. `make ONLY=sonar BUILD=build/sonar test`
# while other parts are in progress. Empty (the default) means everything.
ONLY    ?=
CORE    := fuzzy sys/ math/ fixmath simboard drive_rig testlib sim/parts/ sim/world/ sim/physics/
only     = $(if $(strip $(ONLY)),$(foreach f,$(1),$(if $(strip $(foreach w,$(ONLY) $(CORE),$(findstring $(w),$(f)))),$(f))),$(1))
AVR_DIR := $(BUILD)/avr
HOST_DIR:= $(BUILD)/host
SIM_DIR := $(BUILD)/sim

# ---------------------------------------------------------------- tools and flags
AVR_CC      := avr-gcc
AVR_AR      := avr-ar
AVR_OBJCOPY := avr-objcopy
AVR_SIZE    := avr-size
AVRDUDE     := avrdude
HOST_CC     ?= cc
FUZZ_CC     ?= clang
FUZZ_SECONDS      ?= 60
FUZZ_TEST_SECONDS ?= 10

WARN      := -Wall -Wextra -Werror -Wstrict-prototypes -Wshadow -Wpointer-arith -Wundef
COMMON    := -std=gnu99 $(WARN) -Iinclude -MMD -MP
# EXTRA_AVR_FLAGS: a builder's options, e.g. "-DDEFAULT_GOAL_X_CM=300 -DDEFAULT_GOAL_Y_CM=0".
EXTRA_AVR_FLAGS ?=
AVR_FLAGS := -mmcu=$(MCU) -DF_CPU=$(F_CPU)UL -Os -g -ffunction-sections -fdata-sections \
             -fshort-enums -fno-common $(COMMON) $(EXTRA_AVR_FLAGS)
AVR_LDFL  := -mmcu=$(MCU) -Wl,--gc-sections
HOST_FLAGS:= -O2 -g -fno-common $(COMMON) $(BOARD_HOST_DEFINE_$(BOARD)) -Itest/lib -Itest/host -Isim -Itools/lib -isystem /usr/include/simavr
# libpng: the simulator reads PNG occupancy-grid maps (sim/world/world_map.c).
MAP_LIBS    := -lpng
SIMAVR_LIBS := -lsimavr -lelf -lm $(MAP_LIBS)
# robotsim's desk: simavr's uart_pty part (a thread) for --pty.
DESK_LIBS   := -lsimavrparts -lpthread
# Fuzz builds: the portable sources and the simulator's world code (no simavr) with sanitizers.
FUZZ_SAN  := -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
FUZZ_FLAGS:= -g -O1 $(FUZZ_SAN) -std=gnu99 -Wall -Wextra -Werror -Wno-unused-command-line-argument \
             $(BOARD_HOST_DEFINE_$(BOARD)) -Iinclude -Isim -Itest/lib -Itest/host -Itools/lib -MMD -MP

# ---------------------------------------------------------------- source sets
LIB_SRCS      := $(call only,$(sort $(wildcard src/*/*.c)))
LIB_ASM_SRCS  := $(call only,$(sort $(wildcard src/*/*.S)))
PORTABLE_SRCS := $(filter-out %_avr.c,$(LIB_SRCS))
FW_SRCS       := $(sort $(wildcard firmware/*.c))
TOOL_SRCS     := $(call only,$(sort $(wildcard tools/*.c)))
TOOLS_LIB_SRCS:= $(call only,$(sort $(wildcard tools/lib/*.c)))
SIM_MAIN      := sim/robotsim.c
SIM_TOOL_SRCS := $(call only,$(sort $(wildcard sim/tools/*.c)))
SIM_LIB_SRCS  := $(call only,$(filter-out $(SIM_MAIN) sim/tools/%,$(sort $(wildcard sim/*.c sim/*/*.c))))
HOST_TEST_SRCS:= $(call only,$(sort $(wildcard test/host/test_*.c)))
# testlib and shared test helpers (references, fixtures): every test/host/*.c not a test_*.c,
# with ONLY too (a test ONLY picks needs its helpers, e.g. robotsim_run.c)
TESTLIB_SRCS  := $(sort $(wildcard test/lib/*.c)) \
                 $(filter-out $(wildcard test/host/test_*.c),$(sort $(wildcard test/host/*.c)))
SIM_TESTS     := $(sort $(notdir $(patsubst %/,%,$(dir $(call only,$(wildcard test/sim/*/harness*.c))))))
SIM_TEST_FWS  := $(sort $(notdir $(patsubst %/,%,$(dir $(call only,$(wildcard test/sim/*/fw*.c))))))

# Host tests built again with the sanitizers (the sanitizer builds, below).
SAN_TEST_NAMES := motor odometry link_rx
SAN_DIR   := $(BUILD)/san
SAN_TESTS := $(patsubst test/host/test_%.c,$(SAN_DIR)/san_test_%,$(call only,$(patsubst %,test/host/test_%.c,$(SAN_TEST_NAMES))))

avr_obj  = $(patsubst %.S,$(AVR_DIR)/obj/%.o,$(patsubst %.c,$(AVR_DIR)/obj/%.o,$(1)))
host_obj = $(patsubst %.c,$(HOST_DIR)/obj/%.o,$(1))

AVR_LIB      := $(AVR_DIR)/librobot.a
HOST_LIB     := $(HOST_DIR)/librobot.a
SIM_LIB      := $(SIM_DIR)/libsim.a
TESTLIB      := $(HOST_DIR)/libtest.a
TOOLS_LIB    := $(HOST_DIR)/libtools.a
FIRMWARE     := $(AVR_DIR)/robot.elf
# With FUZZY_SYSTEM: its tables as C, linked ahead of librobot.a (whose paper tables then
# stay out of the firmware).
FUZZY_GEN    := $(if $(FUZZY_SYSTEM),$(BUILD)/gen/fuzzy_system.c)
# The classic baseline for make bench: the same firmware with the artificial potential field
# in place of the fuzzy deflection (src/nav, NAV_CONTROLLER_APF), built from its own objects.
FIRMWARE_APF := $(AVR_DIR)/robot_apf.elf
APF_DIR      := $(BUILD)/avr-apf
apf_obj       = $(patsubst %.S,$(APF_DIR)/obj/%.o,$(patsubst %.c,$(APF_DIR)/obj/%.o,$(1)))
# The settings' migration test (test/sim/settings): the same firmware with a newer settings
# record (two settings more, SETTINGS_TEST_NEWER), built from its own objects.
FIRMWARE_NEXT := $(AVR_DIR)/robot_settings_next.elf
# The EEPROM image of the default settings (make eeprom), set here: the tests list it.
EEPROM_IMAGE := $(AVR_DIR)/robot.eep
# The calibrated robots (make calibrate): robot 1 in real and harsh for demo, tests and
# bench, robot 2 for the calibration's own test. Set here: the tests list them.
CALIB_DIR    := $(BUILD)/calib
calib_image   = $(CALIB_DIR)/robot-$(1)-$(2).eep
CALIB_IMAGES := $(call calib_image,1,real) $(call calib_image,1,harsh) $(call calib_image,2,real)
NEXT_DIR     := $(BUILD)/avr-next
next_obj      = $(patsubst %.S,$(NEXT_DIR)/obj/%.o,$(patsubst %.c,$(NEXT_DIR)/obj/%.o,$(1)))
TOOLS        := $(patsubst tools/%.c,$(HOST_DIR)/%,$(TOOL_SRCS))
HOST_TESTS   := $(patsubst test/host/%.c,$(HOST_DIR)/%,$(HOST_TEST_SRCS))
SIM_TEST_BINS:= $(addprefix $(SIM_DIR)/test_,$(SIM_TESTS))
SIM_TEST_ELFS:= $(patsubst %,$(AVR_DIR)/test_%.elf,$(SIM_TEST_FWS))
ROBOTSIM     := $(SIM_DIR)/robotsim
FUZZ_DIR     := $(BUILD)/fuzz
FUZZ_SRCS    := $(call only,$(sort $(wildcard test/fuzz/fuzz_*.c)))
FUZZ_LIB_SRCS:= $(PORTABLE_SRCS) $(call only,$(sort $(wildcard sim/world/*.c))) $(TOOLS_LIB_SRCS)
FUZZERS      := $(patsubst test/fuzz/%.c,$(FUZZ_DIR)/%,$(FUZZ_SRCS))
fuzz_obj      = $(patsubst %.c,$(FUZZ_DIR)/obj/%.o,$(1))
SIM_TOOLS    := $(patsubst sim/tools/%.c,$(SIM_DIR)/%,$(SIM_TOOL_SRCS))
HOST_ALL     := $(TOOLS) $(SIM_TOOLS) $(if $(call only,$(wildcard $(SIM_MAIN))),$(ROBOTSIM))

.DEFAULT_GOAL := all
.SECONDEXPANSION:
# Keep objects built through pattern chains (not .SECONDARY: with it, make skips rebuilding an
# archive whose newly listed members are missing, e.g. after ONLY changes).
.PRECIOUS: $(HOST_DIR)/obj/%.o $(AVR_DIR)/obj/%.o $(FUZZ_DIR)/obj/%.o $(BUILD)/avr-apf/obj/%.o \
          $(BUILD)/avr-next/obj/%.o \
          $(AVR_DIR)/%.elf
.PHONY: all deps deps-fuzz deps-flash deps-flash-test eeprom flash-eeprom firmware host tests demo \
        test bench bench-fuzzy fuzz flash fuses size fuzzy-plots calibrate _calibrate \
        clean help _all _test _demo _bench _bench_fuzzy _bench_nav _fuzz debug _debug deps-gdb deps-test

# Targets a newcomer types first check the toolchain, then build in a fresh make so that
# freshly installed tools are found.
all: deps
	@$(MAKE) --no-print-directory _all
test: deps-test
	@$(MAKE) --no-print-directory _test
demo: deps
	@test -f "$(DEMO_WORLD)" || { echo "demo: no world file '$(DEMO_WORLD)' (DEMO_WORLD=worlds/NAME.world; see worlds/)" >&2; exit 3; }
	@$(MAKE) --no-print-directory _demo
bench: deps
	@$(MAKE) --no-print-directory _bench
bench-fuzzy: deps
	@$(MAKE) --no-print-directory _bench_fuzzy
fuzz: deps-fuzz
	@$(MAKE) --no-print-directory _fuzz

deps:
	@tools/ensure-deps.sh --with-maps
deps-fuzz:
	@tools/ensure-deps.sh --with-fuzz --with-maps
# The tests also drive avr-gdb and a headless browser (the desk's tests).
deps-test:
	@tools/ensure-deps.sh --with-fuzz --with-gdb --with-browser --with-maps
deps-gdb:
	@tools/ensure-deps.sh --with-gdb --with-maps

_all: firmware host
	@$(MAKE) --no-print-directory size

firmware: $(FIRMWARE) $(FIRMWARE:.elf=.hex) $(FIRMWARE_APF)
host: $(HOST_ALL)
# With ONLY the robot's firmware is not built: it needs every module.
tests: $(HOST_TESTS) $(SIM_TEST_BINS) $(SIM_TEST_ELFS) $(if $(strip $(ONLY)),,$(FIRMWARE)) $(HOST_ALL) \
       $(FUZZERS) $(SAN_TESTS) $(if $(filter %/test_settings,$(SIM_TEST_BINS)),$(FIRMWARE_NEXT))

# make test covers both boards: on the ATmega128 (the default) it also builds the Arduino
# Mega 2560's firmware, simulator and simavr tests in BUILD/mega2560 (a make of its own,
# BOARD=mega2560) and runs its simavr tests (test/sim/*: drivers, firmware, robotsim's
# integration tests) with the others, for one total line. Not with ONLY.
SECOND_BOARD       := $(if $(and $(filter atmega128,$(BOARD)),$(if $(strip $(ONLY)),,1)),mega2560)
SECOND_BOARD_BUILD := $(BUILD)/mega2560
SECOND_BOARD_TESTS := $(if $(SECOND_BOARD),tests-second-board)
SECOND_BOARD_BINS  := $(if $(SECOND_BOARD),$(addprefix $(SECOND_BOARD_BUILD)/sim/test_,$(SIM_TESTS)))
_test: tests $(SECOND_BOARD_TESTS)
	@FUZZ_SECONDS=$(FUZZ_TEST_SECONDS) tools/run-tests.sh $(HOST_TESTS) $(SIM_TEST_BINS) $(FUZZERS) $(SAN_TESTS) \
	  $(SECOND_BOARD_BINS) $(if $(strip $(ONLY)),,tools/lint.sh tools/flash-check.sh tools/format-check.sh)

.PHONY: tests-second-board board-sim-tests
tests-second-board: tests
	@$(MAKE) --no-print-directory BOARD=$(SECOND_BOARD) BUILD=$(SECOND_BOARD_BUILD) board-sim-tests
# What the simavr tests of one board need (the host tests, fuzzers and sanitizer builds are
# the board's alike and run once).
board-sim-tests: $(SIM_TEST_BINS) $(SIM_TEST_ELFS) $(FIRMWARE) $(FIRMWARE:.elf=.hex) $(FIRMWARE_APF) $(FIRMWARE_NEXT) $(HOST_ALL) \
                 $(EEPROM_IMAGE) $(CALIB_IMAGES)

# The flashing check (tools/flash-check.sh) needs avrdude (installed after the tests' other
# groups: one apt-get at a time) and the EEPROM image.
test: deps-flash-test
deps-flash-test: deps-test
	@tools/ensure-deps.sh --with-avrdude
tests: $(if $(strip $(ONLY)),,$(EEPROM_IMAGE))
tests: $(if $(strip $(ONLY)),,$(CALIB_IMAGES))

# The style check (tools/format-check.sh) needs clang-format, installed after the other
# groups (one apt-get at a time). make format rewrites the files in place.
test: deps-format-test
deps-format-test: deps-flash-test
	@tools/ensure-deps.sh --with-format
.PHONY: format deps-format deps-format-test
format: deps-format
	@tools/format-check.sh --fix
deps-format:
	@tools/ensure-deps.sh --with-format

_fuzz: $(FUZZERS)
	@FUZZ_SECONDS=$(FUZZ_SECONDS) tools/run-tests.sh $(FUZZERS)

# The main job: the firmware drives the simulated robot across the demo field. The outputs
# are named only for a run that ran (exit 0-2, 4, 5); bad input (3) is robotsim's message.
# The robot is robot seed 1, calibrated (make calibrate), with its own copy of the EEPROM.
DEMO_WORLD ?= worlds/demo.world
_demo: _all $(call calib_image,1,real)
	@echo "robotsim: running $(FIRMWARE) in simavr on $(DEMO_WORLD) (robot 1, calibrated: $(call calib_image,1,real))"
	@cp $(call calib_image,1,real) $(BUILD)/demo.eep
	@$(ROBOTSIM) --svg $(BUILD)/demo.svg --html $(BUILD)/demo.html --csv $(BUILD)/demo.csv \
	  --eeprom $(BUILD)/demo.eep --uart-log $(BUILD)/demo-uart.log $(DEMO_WORLD); rc=$$?; \
	  case $$rc in 0|1|2|4|5) \
	  echo "picture: $(BUILD)/demo.svg  replay: $(BUILD)/demo.html (open them in a browser)"; \
	  echo "per-step data: $(BUILD)/demo.csv  robot's link: $(BUILD)/demo-uart.log";; esac; exit $$rc

# The demo world with the firmware held at reset until avr-gdb (started here) continues;
# quitting gdb ends the run with its summary (build/debug.log has robotsim's output).
GDB_PORT ?= 1234
debug: deps-gdb
	@$(MAKE) --no-print-directory _debug
_debug: $(FIRMWARE) $(ROBOTSIM)
	@test -f "$(DEMO_WORLD)" || { echo "debug: no world file '$(DEMO_WORLD)'" >&2; exit 3; }
	@$(ROBOTSIM) --gdb $(GDB_PORT) $(DEMO_WORLD) >$(BUILD)/debug.log 2>&1 & pid=$$!; \
	  i=0; until grep -q '^gdb: port' $(BUILD)/debug.log 2>/dev/null; do \
	    i=$$((i + 1)); if [ $$i -gt 50 ] || ! kill -0 $$pid 2>/dev/null; then \
	      cat $(BUILD)/debug.log >&2; kill $$pid 2>/dev/null; exit 1; fi; sleep 0.1; done; \
	  avr-gdb -q -ex 'target remote :$(GDB_PORT)' $(FIRMWARE); \
	  kill -INT $$pid 2>/dev/null; wait $$pid; tail -n 2 $(BUILD)/debug.log

# Fuzzy engine cycles, firmware size, stack and CPU load, navigation over random worlds for
# each controller (tools/bench.sh; BENCH_WORLDS worlds per level, 3 levels), in `real` with
# robot 1 calibrated and again uncalibrated.
BENCH_WORLDS ?= 34
_bench: _bench_fuzzy _bench_nav $(FIRMWARE) $(FIRMWARE_APF) $(ROBOTSIM) $(SIM_TOOLS) $(call calib_image,1,real)
# The fault matrix's block of tools/bench.sh drives robot 1 calibrated in harsh too.
_bench: $(call calib_image,1,harsh)
	@MCU=$(MCU) tools/bench.sh $(BUILD) $(BENCH_WORLDS)

# Cycles and stack per navigation step on the simulated ATmega128 (20000 random steps).
_bench_nav: $(SIM_DIR)/test_nav_avr $(AVR_DIR)/test_nav_avr.elf
	@$(SIM_DIR)/test_nav_avr --bench -k bench $(AVR_DIR)/test_nav_avr.elf | grep -E '^[a-z_]+=' \
	  || { echo "bench-nav: failed" >&2; exit 1; }

# Cycles per inference on the simulated ATmega128, and the engine's flash (code + tables).
_bench_fuzzy: $(SIM_DIR)/test_fuzzy_avr $(AVR_DIR)/test_fuzzy_avr.elf $(call avr_obj,$(wildcard src/fuzzy/*.c src/fuzzy/*.S))
	@$(SIM_DIR)/test_fuzzy_avr --bench -k bench $(AVR_DIR)/test_fuzzy_avr.elf | grep -E '^[a-z_]+=' \
	  || { echo "bench-fuzzy: failed" >&2; exit 1; }
	@$(AVR_SIZE) -t $(call avr_obj,$(wildcard src/fuzzy/*.c src/fuzzy/*.S)) | awk 'END { print "fuzzy_flash_bytes=" $$1 + $$2 }'

# The pictures of the paper's controller in docs/img (a test checks they are current).
fuzzy-plots: $(HOST_DIR)/fuzzy_tool
	$(HOST_DIR)/fuzzy_tool plot --svg docs/img/fuzzy_membership.svg --only membership
	$(HOST_DIR)/fuzzy_tool plot --svg docs/img/fuzzy_surface.svg --only surface

size: $(FIRMWARE)
	@$(AVR_SIZE) -C --mcu=$(MCU) $(FIRMWARE) | grep -E 'Program|Data'

# ---------------------------------------------------------------- flashing (avrdude)
AVRDUDE_OPTS = -p $(BOARD_PART_$(BOARD)) -c $(PROGRAMMER) -P $(PORT) $(if $(BAUD),-b $(BAUD)) $(if $(BITCLOCK),-B $(BITCLOCK)) \
               $(if $(filter wiring,$(PROGRAMMER)),-D)
# A serial bootloader needs a serial port, and cannot write fuses.
flash_port_check = @case "$(PROGRAMMER):$(PORT)" in urclock:usb|wiring:usb) echo "make $@: PROGRAMMER=$(PROGRAMMER) needs \
  the serial PORT of the board, e.g. PORT=$(if $(filter wiring,$(PROGRAMMER)),/dev/ttyACM0,/dev/ttyUSB0)" >&2; exit 1;; esac

deps-flash:
	@tools/ensure-deps.sh --with-avrdude

flash: deps-flash $(FIRMWARE:.elf=.hex)
	$(flash_port_check)
	$(AVRDUDE) $(AVRDUDE_OPTS) -U flash:w:$(FIRMWARE:.elf=.hex):i

fuses: deps-flash
	@case "$(PROGRAMMER)" in urclock|wiring) echo "make fuses: a bootloader ($(PROGRAMMER)) cannot write fuses: use an ISP \
	  programmer (PROGRAMMER=usbasp, avrisp2, ...)$(if $(filter mega2560,$(BOARD)),,$(comma) with BOOTLOADER=urboot if the chip has it)" >&2; exit 1;; esac
	$(AVRDUDE) $(AVRDUDE_OPTS) -U lfuse:w:$(LFUSE):m -U hfuse:w:$(HFUSE):m -U efuse:w:$(EFUSE):m

# The EEPROM image of the built-in settings, made by the firmware itself in simavr.
eeprom: $(EEPROM_IMAGE)
$(EEPROM_IMAGE): $(FIRMWARE) $(SIM_DIR)/eeprom_image
	$(SIM_DIR)/eeprom_image $(FIRMWARE) $@

# ---------------------------------------------------------------- the calibrated robot
# The simulated robot calibrated as a builder calibrates a real one (README "Calibrating";
# sim/tools/calibrate.c): calibrate motors with the wheels lifted, a distance run, UMBmark
# squares, straight runs for the wheels' ratio, spins and arcs, saved. BUILD/calib/robot-SEED-PROFILE.eep is its EEPROM, .txt beside it the
# figures, -logs/ each robotsim run. Built once per robot and profile (again when the
# firmware or robotsim change); make demo, the tests and make bench use robot 1's.
ROBOT_SEED ?= 1
PROFILE    ?= real
calibrate: deps
	@$(MAKE) --no-print-directory _calibrate
_calibrate: $(call calib_image,$(ROBOT_SEED),$(PROFILE))
	@cat $(<:.eep=.txt)

$(CALIB_DIR)/robot-%.eep: $(FIRMWARE) $(ROBOTSIM) $(SIM_DIR)/calibrate
	@mkdir -p $(@D)
	@stem=$*; seed=$${stem%-*}; profile=$${stem##*-}; \
	  echo "calibrate: robot seed $$seed, profile $$profile (once; the figures: $(@:.eep=.txt))"; \
	  rm -rf $(@:.eep=.part.eep) $(@:.eep=-logs); \
	  if $(SIM_DIR)/calibrate --robot-seed "$$seed" --profile "$$profile" --robot-info \
	       --eeprom $(@:.eep=.part.eep) --logs $(@:.eep=-logs) >$(@:.eep=.txt) 2>&1; \
	  then mv $(@:.eep=.part.eep) $@; else cat $(@:.eep=.txt) >&2; rm -f $(@:.eep=.part.eep); exit 1; fi

flash-eeprom: deps-flash $(EEPROM_IMAGE)
	$(flash_port_check)
	$(AVRDUDE) $(AVRDUDE_OPTS) -U eeprom:w:$(EEPROM_IMAGE):i

clean:
	rm -rf $(BUILD)

help:
	@sed -n '3,/^#$$/p' Makefile | sed -e '/^#$$/d' -e 's/^# \{0,1\}//'

# ---------------------------------------------------------------- AVR build
$(AVR_DIR)/obj/%.o: %.c
	@mkdir -p $(@D)
	$(AVR_CC) $(AVR_FLAGS) -c $< -o $@

$(AVR_DIR)/obj/%.o: %.S
	@mkdir -p $(@D)
	$(AVR_CC) $(AVR_FLAGS) -c $< -o $@

$(AVR_LIB): $(call avr_obj,$(LIB_SRCS) $(LIB_ASM_SRCS))
	@mkdir -p $(@D)
	rm -f $@ && $(AVR_AR) rcs $@ $^

$(FIRMWARE): $(call avr_obj,$(FW_SRCS) $(FUZZY_GEN)) $(AVR_LIB)
	$(AVR_CC) $(AVR_LDFL) -Wl,-Map=$(@:.elf=.map) $^ -o $@

$(APF_DIR)/obj/%.o: %.c
	@mkdir -p $(@D)
	$(AVR_CC) $(AVR_FLAGS) -DNAV_CONTROLLER_APF=1 -c $< -o $@

$(APF_DIR)/obj/%.o: %.S
	@mkdir -p $(@D)
	$(AVR_CC) $(AVR_FLAGS) -DNAV_CONTROLLER_APF=1 -c $< -o $@

$(FIRMWARE_APF): $(call apf_obj,$(FW_SRCS) $(FUZZY_GEN) $(filter-out $(if $(FUZZY_GEN),src/fuzzy/fuzzy_rules.c),$(LIB_SRCS)) $(LIB_ASM_SRCS))
	$(AVR_CC) $(AVR_LDFL) -Wl,-Map=$(@:.elf=.map) $^ -o $@

$(NEXT_DIR)/obj/%.o: %.c
	@mkdir -p $(@D)
	$(AVR_CC) $(AVR_FLAGS) -DSETTINGS_TEST_NEWER=1 -c $< -o $@

$(NEXT_DIR)/obj/%.o: %.S
	@mkdir -p $(@D)
	$(AVR_CC) $(AVR_FLAGS) -DSETTINGS_TEST_NEWER=1 -c $< -o $@

$(FIRMWARE_NEXT): $(call next_obj,$(FW_SRCS) $(LIB_SRCS) $(LIB_ASM_SRCS))
	$(AVR_CC) $(AVR_LDFL) $^ -o $@

$(AVR_DIR)/test_%.elf: $$(call avr_obj,$$(wildcard test/sim/$$*/fw*.c)) $(AVR_LIB)
	$(AVR_CC) $(AVR_LDFL) -Wl,-Map=$(@:.elf=.map) $^ -o $@

$(FUZZY_GEN): $(FUZZY_SYSTEM) $(HOST_DIR)/fuzzy_tool
	@mkdir -p $(@D)
	$(HOST_DIR)/fuzzy_tool import --firmware $(FUZZY_SYSTEM) -o $@

%.hex: %.elf
	$(AVR_OBJCOPY) -O ihex -R .eeprom $< $@

# ---------------------------------------------------------------- host build
$(HOST_DIR)/obj/%.o: %.c
	@mkdir -p $(@D)
	$(HOST_CC) $(HOST_FLAGS) -c $< -o $@

$(HOST_LIB): $(call host_obj,$(PORTABLE_SRCS))
	@mkdir -p $(@D)
	rm -f $@ && ar rcs $@ $^

$(TESTLIB): $(call host_obj,$(TESTLIB_SRCS))
	@mkdir -p $(@D)
	rm -f $@ && ar rcs $@ $^

$(SIM_LIB): $(call host_obj,$(SIM_LIB_SRCS))
	@mkdir -p $(@D)
	rm -f $@ && ar rcs $@ $^

$(TOOLS_LIB): $(call host_obj,$(TOOLS_LIB_SRCS))
	@mkdir -p $(@D)
	rm -f $@ && ar rcs $@ $^

$(HOST_DIR)/%: $(HOST_DIR)/obj/tools/%.o $(TOOLS_LIB) $(HOST_LIB)
	$(HOST_CC) $^ -lm -o $@

# logview draws with the simulator's picture and replay code (no simavr in what it uses).
$(HOST_DIR)/logview: $(HOST_DIR)/obj/tools/logview.o $(SIM_LIB) $(HOST_LIB)
	$(HOST_CC) $^ -lm $(MAP_LIBS) -o $@

$(HOST_DIR)/test_%: $(HOST_DIR)/obj/test/host/test_%.o $(TESTLIB) $(SIM_LIB) $(TOOLS_LIB) $(HOST_LIB)
	$(HOST_CC) $^ $(SIMAVR_LIBS) -o $@

$(SIM_DIR)/test_%: $$(call host_obj,$$(wildcard test/sim/$$*/harness*.c)) $(TESTLIB) $(SIM_LIB) $(HOST_LIB)
	@mkdir -p $(@D)
	$(HOST_CC) $^ $(SIMAVR_LIBS) -o $@

# ---------------------------------------------------------------- fuzz build
$(FUZZ_DIR)/obj/%.o: %.c
	@mkdir -p $(@D)
	$(FUZZ_CC) $(FUZZ_FLAGS) -fsanitize=fuzzer-no-link -c $< -o $@

$(FUZZ_DIR)/libfuzzsrc.a: $(call fuzz_obj,$(FUZZ_LIB_SRCS))
	@mkdir -p $(@D)
	rm -f $@ && ar rcs $@ $^

$(FUZZ_DIR)/fuzz_%: $(FUZZ_DIR)/obj/test/fuzz/fuzz_%.o $(FUZZ_DIR)/libfuzzsrc.a
	$(FUZZ_CC) $(FUZZ_SAN) -fsanitize=fuzzer $^ -lm $(MAP_LIBS) -o $@

# The desk test reads the replay page's screenshot with libpng when it is there (it is
# installed with the browser: tools/ensure-deps.sh --with-browser).
DESK_PNG := $(if $(wildcard /usr/include/png.h),1)
$(HOST_DIR)/obj/test/sim/desk/harness.o: HOST_FLAGS += -DDESK_HAVE_PNG=$(if $(DESK_PNG),1,0)
$(SIM_DIR)/test_desk: SIMAVR_LIBS += $(if $(DESK_PNG),-lpng)

# ---------------------------------------------------------------- sanitizer builds
# Host tests built again with ASan and UBSan, for the code whose arithmetic is easiest to
# get subtly wrong: the motor's speed loop and odometry (fixed point), the link's receive
# ring. An overflow, a shift of a negative value or a stray access fails make test.
# build/san/san_test_NAME, from test/host/test_NAME.c.
# (SAN_TEST_NAMES, SAN_DIR and SAN_TESTS are set with the source sets above: the tests
# target's prerequisites are expanded where it is read.)
san_obj    = $(patsubst %.c,$(SAN_DIR)/obj/%.o,$(1))
.PRECIOUS: $(SAN_DIR)/obj/%.o

$(SAN_DIR)/obj/%.o: %.c
	@mkdir -p $(@D)
	$(FUZZ_CC) $(FUZZ_FLAGS) -c $< -o $@

$(SAN_DIR)/libsan.a: $(call san_obj,$(PORTABLE_SRCS) test/lib/testlib.c)
	rm -f $@ && ar rcs $@ $^

$(SAN_DIR)/san_test_%: $(SAN_DIR)/obj/test/host/test_%.o $(SAN_DIR)/libsan.a
	$(FUZZ_CC) $(FUZZ_SAN) $^ -lm -o $@

$(ROBOTSIM): $(call host_obj,$(SIM_MAIN)) $(SIM_LIB) $(HOST_LIB)
	@mkdir -p $(@D)
	$(HOST_CC) $^ $(SIMAVR_LIBS) $(DESK_LIBS) -o $@

$(SIM_TOOLS): $(SIM_DIR)/%: $(HOST_DIR)/obj/sim/tools/%.o $(SIM_LIB) $(HOST_LIB)
	@mkdir -p $(@D)
	$(HOST_CC) $^ $(SIMAVR_LIBS) -o $@

# (Not another board's build nested below this one: build/mega2560 under build.)
-include $(shell find $(BUILD) -path $(BUILD)/mega2560 -prune -o -name '*.d' -print 2>/dev/null)
