# Builds firmware.elf (and firmware.hex) for the ATmega2560 at 16 MHz with
# avr-gcc and avr-libc; `make ikbench.elf` builds the IK bench the emulator
# tests run. Nothing outside this folder is needed.
MCU = atmega2560
CC = avr-gcc
OBJCOPY = avr-objcopy
SIZE = avr-size
CFLAGS = -mmcu=$(MCU) -DF_CPU=16000000UL -Os -std=gnu11 -Wall -Wextra -Werror
HEADERS = firmware.h config.h
FIRMWARE = main.c pwm.c link.c ik.c config.c

all: firmware.elf firmware.hex

firmware.elf: $(FIRMWARE) $(HEADERS)
	$(CC) $(CFLAGS) -o $@ $(FIRMWARE) -lm
	$(SIZE) $@

firmware.hex: firmware.elf
	$(OBJCOPY) -O ihex -R .eeprom $< $@

ikbench.elf: ikbench.c ik.c config.c $(HEADERS)
	$(CC) $(CFLAGS) -o $@ ikbench.c ik.c config.c -lm

clean:
	rm -f firmware.elf firmware.hex ikbench.elf

.PHONY: all clean
