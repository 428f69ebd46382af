# The robot's firmware for the Arduino UNO (ATmega328P, 16 MHz), built with Debian's
# gcc-avr against Debian's arduino-core-avr; no IDE, PlatformIO or arduino-cli.
#
#   make            generated/tables.h from conf/, then build/mazebot.elf and .hex, with the
#                   flash and static RAM gates
#   make header     only regenerate generated/tables.h (python -m mazebot_lab.firmware header)
#   make flash PORT=/dev/ttyACM0   upload over the UNO's bootloader with avrdude
#   make simavr     build/mazebot.elf and build/libmazebot_simavr.so, the harness that runs
#                   it in simavr (simavr/harness.c against Debian's libsimavr-dev)
#   make clean
#
# OVERRIDES='controller=paper localization=y_and_z' generates the header for another
# composed config. GENERATED=DIR builds against DIR/tables.h written by the caller (nothing
# is regenerated then), BUILD=DIR puts the objects elsewhere.

ARDUINO ?= /usr/share/arduino/hardware/arduino/avr
PYTHON ?= $(firstword $(wildcard ../.venv/bin/python) python3)
PORT ?= /dev/ttyACM0
OVERRIDES ?=
MCU := atmega328p
F_CPU := 16000000L
FLASH_MAX := 32256   # 32 KiB less the 512-byte Optiboot bootloader
RAM_MAX := 1536      # of 2048 bytes: the rest is stack

CORE_DIR := $(ARDUINO)/cores/arduino
VARIANT_DIR := $(ARDUINO)/variants/standard
WIRE_DIR := $(ARDUINO)/libraries/Wire/src
BUILD ?= build
GENERATED ?= generated

CC := avr-gcc
CXX := avr-g++
OBJCOPY := avr-objcopy
SIZE := avr-size

# Debian 12's Arduino core does not compile with gcc-avr 5.4 without DECIMAL_DIG. The
# I2C buffers hold the magnetometer's 6 bytes (32 by default). The UART's send buffer holds
# one tick's budget (48 bytes at 9600 baud: a 44-byte telemetry frame plus an ack) without
# blocking; its receive buffer is read every loop pass, and at 9600 baud the longest pass
# (the QTR reads, 8 ms at most) brings 8 bytes: 32 is ample (both 64 by default).
DEFS := -mmcu=$(MCU) -DF_CPU=$(F_CPU) -DARDUINO=10819 -DARDUINO_AVR_UNO -DARDUINO_ARCH_AVR \
	-DDECIMAL_DIG=9 -DTWI_BUFFER_LENGTH=8 -DSERIAL_TX_BUFFER_SIZE=64 \
	-DSERIAL_RX_BUFFER_SIZE=32
INCLUDES := -Icore -I$(GENERATED) -Imazebot -I$(CORE_DIR) -I$(VARIANT_DIR) -I$(WIRE_DIR) \
	-I$(WIRE_DIR)/utility
COMMON := $(DEFS) $(INCLUDES) -Os -ffunction-sections -fdata-sections -MMD -MP
CFLAGS := $(COMMON) -std=gnu11
CXXFLAGS := $(COMMON) -std=gnu++11 -fno-exceptions -fno-threadsafe-statics
WARN := -Wall -Wextra   # on our own sources; the Arduino core builds with its own habits
LDFLAGS := -mmcu=$(MCU) -Os -Wl,--gc-sections

OWN_C := $(wildcard core/*.c) mazebot/params.c
OWN_CXX := $(wildcard mazebot/*.cpp)
ARDUINO_C := $(wildcard $(CORE_DIR)/*.c) $(WIRE_DIR)/utility/twi.c
ARDUINO_CXX := $(wildcard $(CORE_DIR)/*.cpp) $(WIRE_DIR)/Wire.cpp
ARDUINO_S := $(wildcard $(CORE_DIR)/*.S)

OBJS := $(patsubst %.c,$(BUILD)/own/%.o,$(OWN_C)) \
	$(patsubst %.cpp,$(BUILD)/own/%.o,$(OWN_CXX)) \
	$(BUILD)/own/mazebot/mazebot.ino.o \
	$(patsubst $(ARDUINO)/%.c,$(BUILD)/arduino/%.o,$(ARDUINO_C)) \
	$(patsubst $(ARDUINO)/%.cpp,$(BUILD)/arduino/%.o,$(ARDUINO_CXX)) \
	$(patsubst $(ARDUINO)/%.S,$(BUILD)/arduino/%.o,$(ARDUINO_S))

.PHONY: all header size flash clean simavr simavr-tools

all: $(BUILD)/mazebot.hex size

header:
	$(PYTHON) -m mazebot_lab.firmware header -o generated/tables.h $(OVERRIDES)

# Regenerated on every build; the file is rewritten only when its text changes.
ifeq ($(GENERATED),generated)
generated/tables.h: header
endif

$(BUILD)/own/%.o: %.c | $(GENERATED)/tables.h
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS) $(WARN) -c $< -o $@

$(BUILD)/own/%.o: %.cpp | $(GENERATED)/tables.h
	@mkdir -p $(dir $@)
	$(CXX) $(CXXFLAGS) $(WARN) -c $< -o $@

# The sketch is C++ with Arduino.h in front, as the IDE compiles it.
$(BUILD)/own/mazebot/mazebot.ino.o: mazebot/mazebot.ino | $(GENERATED)/tables.h
	@mkdir -p $(dir $@)
	$(CXX) $(CXXFLAGS) $(WARN) -x c++ -include Arduino.h -c $< -o $@

$(BUILD)/arduino/%.o: $(ARDUINO)/%.c
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS) -c $< -o $@

$(BUILD)/arduino/%.o: $(ARDUINO)/%.cpp
	@mkdir -p $(dir $@)
	$(CXX) $(CXXFLAGS) -c $< -o $@

$(BUILD)/arduino/%.o: $(ARDUINO)/%.S
	@mkdir -p $(dir $@)
	$(CC) $(COMMON) -x assembler-with-cpp -c $< -o $@

$(BUILD)/mazebot.elf: $(OBJS)
	$(CC) $(LDFLAGS) -o $@ $^ -lm

$(BUILD)/mazebot.hex: $(BUILD)/mazebot.elf
	$(OBJCOPY) -O ihex -R .eeprom $< $@

# flash = .text + .data (the initial values live in flash); static RAM = .data + .bss
size: $(BUILD)/mazebot.elf
	@$(SIZE) $< | awk -v fmax=$(FLASH_MAX) -v rmax=$(RAM_MAX) 'NR == 2 { \
		flash = $$1 + $$2; ram = $$2 + $$3; \
		printf "flash %d of %d bytes, static RAM %d of %d bytes\n", flash, fmax, ram, rmax; \
		if (flash > fmax || ram > rmax) { print "size gate failed"; exit 1 } }'

# The simavr harness: a shared library the simavr backend loads with ctypes.
SIMAVR_INCLUDE ?= /usr/include/simavr
HOST_CC ?= cc
simavr: simavr-tools $(BUILD)/mazebot.elf $(BUILD)/libmazebot_simavr.so size

simavr-tools:
	@command -v $(CC) >/dev/null || { echo "error: $(CC) is not on the PATH" \
		"(apt-get install gcc-avr avr-libc arduino-core-avr)" >&2; exit 1; }
	@test -d $(CORE_DIR) || { echo "error: the Arduino core $(CORE_DIR) is missing" \
		"(apt-get install arduino-core-avr)" >&2; exit 1; }

$(BUILD)/libmazebot_simavr.so: simavr/harness.c
	@test -f $(SIMAVR_INCLUDE)/sim_avr.h || { echo "error: libsimavr-dev is not installed" \
		"($(SIMAVR_INCLUDE)/sim_avr.h is missing; apt-get install simavr libsimavr-dev" \
		"libsimavrparts1)" >&2; exit 1; }
	@mkdir -p $(dir $@)
	$(HOST_CC) -std=gnu11 -O2 -fPIC -shared -Wall -Wextra -o $@ $< -lsimavr -lm

flash: $(BUILD)/mazebot.hex
	avrdude -p $(MCU) -c arduino -P $(PORT) -b 115200 -D -U flash:w:$<:i

clean:
	rm -rf $(BUILD)

-include $(OBJS:.o=.d)
