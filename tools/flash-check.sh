#!/bin/sh
# What can be checked of flashing without a board, counted as one test by make test:
#  - avrdude knows the part (m128: 128 KB flash, 4 KB EEPROM, three fuse bytes) and the
#    programmers the README names (usbasp, avrisp2, stk500v2, urclock);
#  - make flash / fuses / flash-eeprom build the avrdude command lines the README shows,
#    for an ISP programmer and for the urboot bootloader, and refuse what cannot work;
#  - the fuse values decode to what the README says, bit by bit (SPI programming kept on,
#    ATmega103 compatibility off, EEPROM kept through a chip erase, the boot section);
#  - robot.hex holds exactly the ELF's flash image, robot.eep is Intel HEX the firmware
#    boots on with settings=eeprom;
#  - where avrdude has its dryrun programmer (7.2 and later) it programs all of it into
#    that; avrdude 7.1 (Debian 12) has none, which the log says;
#  - the Arduino Mega 2560 (BOARD=mega2560, built in BUILD/mega2560): avrdude knows m2560
#    and the wiring programmer, make flash goes through its stk500v2 bootloader, make fuses
#    refuses the bootloader and its ISP fuses decode as the Makefile says; an unknown BOARD
#    is refused.
#   tools/flash-check.sh [BUILD]      (default build)
set -u
cd "$(dirname "$0")/.."
build=${1:-build}
fails=0
passes=0
ok() { echo "ok   $1"; passes=$((passes + 1)); }
bad() { echo "FAIL $1"; fails=$((fails + 1)); }
check() { # check WHAT COMMAND...: the command's success
	what=$1; shift
	if "$@" >/dev/null 2>&1; then ok "$what"; else bad "$what"; fi
}
tmp=$(mktemp -d) || exit 1
trap 'rm -rf "$tmp"' EXIT

if ! command -v avrdude >/dev/null 2>&1; then
	echo "FAIL avrdude is not installed (tools/ensure-deps.sh --with-avrdude)"
	echo "summary: 0 passed, 1 failed"
	exit 1
fi
avrdude 2>&1 | grep -i 'version' | head -n 1

# The part and the programmers.
avrdude -p m128/S >"$tmp/part" 2>&1
check "avrdude knows the ATmega128" grep -q 'desc *= "ATmega128"' "$tmp/part"
awk '/memory "flash"/ { f = 1 } f && /size/ { print; exit }' "$tmp/part" | grep -q '0x20000' \
	&& ok "its flash: 128 KB" || bad "its flash: 128 KB"
awk '/memory "eeprom"/ { f = 1 } f && /size/ { print; exit }' "$tmp/part" | grep -q '4096' \
	&& ok "its EEPROM: 4096 bytes" || bad "its EEPROM: 4096 bytes"
for m in lfuse hfuse efuse; do
	check "its $m" grep -q "memory \"$m\"" "$tmp/part"
done
for p in usbasp avrisp2 stk500v2 urclock; do
	check "programmer $p" sh -c "avrdude -c $p/S 2>&1 | grep -q '^# $p\$'"
done

# The command lines.
mk() { make --no-print-directory -n "$@" BUILD="$build" 2>&1; }
hex="$build/avr/robot.hex"
eep="$build/avr/robot.eep"
mk flash | grep -q -- "avrdude -p m128 -c usbasp -P usb .*-U flash:w:$hex:i" \
	&& ok "make flash: usbasp on usb" || bad "make flash: usbasp on usb"
mk flash PROGRAMMER=urclock PORT=/dev/ttyUSB0 | grep -q -- "-c urclock -P /dev/ttyUSB0 .*-U flash:w:$hex:i" \
	&& ok "make flash: urclock on a serial port" || bad "make flash: urclock on a serial port"
mk flash PROGRAMMER=stk500v2 PORT=/dev/ttyACM0 BITCLOCK=10 | grep -q -- "-c stk500v2 -P /dev/ttyACM0 .*-B 10" \
	&& ok "make flash: stk500v2, bit clock" || bad "make flash: stk500v2, bit clock"
if make --no-print-directory flash PROGRAMMER=urclock BUILD="$build" >"$tmp/o" 2>&1; then
	bad "make flash PROGRAMMER=urclock without a PORT is refused"
else
	grep -q "needs the serial PORT" "$tmp/o" && ok "make flash PROGRAMMER=urclock without a PORT is refused" \
		|| bad "make flash PROGRAMMER=urclock without a PORT is refused"
fi
if make --no-print-directory fuses PROGRAMMER=urclock PORT=/dev/ttyUSB0 BUILD="$build" >"$tmp/o" 2>&1; then
	bad "make fuses through a bootloader is refused"
else
	grep -q "cannot write fuses" "$tmp/o" && ok "make fuses through a bootloader is refused" \
		|| bad "make fuses through a bootloader is refused"
fi
mk flash-eeprom | grep -q -- "-U eeprom:w:$eep:i" && ok "make flash-eeprom" || bad "make flash-eeprom"

# The fuses, bit by bit (0 = programmed).
fuse() { mk fuses "$@" | sed -n "s/.*-U $FUSE:w:\(0x[0-9A-Fa-f]*\):m.*/\1/p"; }
FUSE=lfuse; l=$(fuse); FUSE=hfuse; h=$(fuse); h_boot=$(fuse BOOTLOADER=urboot); FUSE=efuse; e=$(fuse)
echo "     fuses: lfuse=$l hfuse=$h (with urboot $h_boot) efuse=$e"
bit() { echo $(( ($1 >> $2) & 1 )); }
[ -n "$l" ] && [ "$((l & 0x0F))" -eq 15 ] && [ "$(bit "$l" 4)$(bit "$l" 5)" = 11 ] \
	&& ok "lfuse: external crystal, slow rising power" || bad "lfuse: external crystal, slow rising power"
[ -n "$l" ] && [ "$(bit "$l" 6)$(bit "$l" 7)" = 00 ] && ok "lfuse: brown-out detection on at 4.0 V" \
	|| bad "lfuse: brown-out detection on at 4.0 V"
for v in "$h" "$h_boot"; do
	[ -n "$v" ] && [ "$(bit "$v" 5)" = 0 ] && [ "$(bit "$v" 4)" = 0 ] && [ "$(bit "$v" 6)$(bit "$v" 7)" = 11 ] \
		&& [ "$(bit "$v" 3)" = 0 ] \
		&& ok "hfuse $v: SPI programming on, CKOPT, JTAG and OCD off, EEPROM kept" \
		|| bad "hfuse $v: SPI programming on, CKOPT, JTAG and OCD off, EEPROM kept"
done
[ -n "$h" ] && [ "$(bit "$h" 0)" = 1 ] && ok "hfuse $h: reset starts the application" \
	|| bad "hfuse $h: reset starts the application"
[ -n "$h_boot" ] && [ "$(bit "$h_boot" 0)" = 0 ] && [ "$(bit "$h_boot" 1)$(bit "$h_boot" 2)" = 11 ] \
	&& ok "hfuse $h_boot: reset starts the 512-word boot section" \
	|| bad "hfuse $h_boot: reset starts the 512-word boot section"
[ -n "$e" ] && [ "$(bit "$e" 1)" = 1 ] && [ "$(bit "$e" 0)" = 1 ] \
	&& ok "efuse $e: ATmega103 compatibility off, watchdog under software control" \
	|| bad "efuse $e: ATmega103 compatibility off, watchdog under software control"

# The files.
# hex_image_check LABEL HEX ELF: the Intel HEX file holds exactly the ELF's flash image.
hex_image_check() {
	if [ -f "$2" ] && avr-objcopy -I ihex -O binary "$2" "$tmp/hex.bin" 2>/dev/null &&
	   avr-objcopy -O binary -R .eeprom -R .noinit -R .bss "$3" "$tmp/elf.bin" 2>/dev/null &&
	   cmp -s "$tmp/hex.bin" "$tmp/elf.bin"; then
		ok "$1 is the ELF's flash image ($(wc -c <"$tmp/hex.bin") bytes)"
	else
		bad "$1 is the ELF's flash image ($2)"
	fi
}
hex_image_check robot.hex "$hex" "$build/avr/robot.elf"
if [ -f "$eep" ] && avr-objcopy -I ihex -O binary "$eep" "$tmp/eep.bin" 2>/dev/null &&
   [ "$(wc -c <"$tmp/eep.bin")" -le 4096 ]; then
	ok "robot.eep is Intel HEX within the EEPROM"
	cp "$eep" "$tmp/robot.eep"
	printf '@0.2 get vmax\n' >"$tmp/u"
	"$build/sim/robotsim" --firmware "$build/avr/robot.elf" --eeprom "$tmp/robot.eep" --uart "$tmp/u" \
		--uart-log "$tmp/log" --timeout 0.5 worlds/open_field.world >/dev/null 2>&1
	grep -q "settings=eeprom" "$tmp/log" 2>/dev/null && grep -q "ok get vmax=25.0" "$tmp/log" \
		&& ok "the firmware boots on robot.eep with settings=eeprom" \
		|| bad "the firmware boots on robot.eep with settings=eeprom"
else
	bad "robot.eep is Intel HEX within the EEPROM"
fi

# A dry run, where avrdude has one.
if avrdude -c dryrun/S 2>&1 | grep -q '^# dryrun$'; then
	check "avrdude dryrun: flash, EEPROM and fuses" avrdude -c dryrun -p m128 -U "flash:w:$hex:i" \
		-U "eeprom:w:$eep:i" -U "lfuse:w:$l:m" -U "hfuse:w:$h:m" -U "efuse:w:$e:m"
else
	echo "     (this avrdude has no dryrun programmer, new in 7.2: nothing was programmed)"
fi

# The Arduino Mega 2560: its stk500v2 bootloader (avrdude's wiring programmer).
mega="$build/mega2560"
mkm() { make --no-print-directory -n "$@" BOARD=mega2560 BUILD="$mega" 2>&1; }
avrdude -p m2560/S >"$tmp/part2560" 2>&1
check "avrdude knows the ATmega2560" grep -q 'desc *= "ATmega2560"' "$tmp/part2560"
awk '/memory "flash"/ { f = 1 } f && /size/ { print; exit }' "$tmp/part2560" | grep -q '0x40000' \
	&& ok "its flash: 256 KB" || bad "its flash: 256 KB"
check "programmer wiring" sh -c "avrdude -c wiring/S 2>&1 | grep -q '^# wiring\$'"
mkm flash | grep -q -- "avrdude -p m2560 -c wiring -P /dev/ttyACM0 -b 115200 .*-D -U flash:w:$mega/avr/robot.hex:i" \
	&& ok "make flash BOARD=mega2560: wiring on /dev/ttyACM0, 115200 baud, no chip erase" \
	|| bad "make flash BOARD=mega2560: wiring on /dev/ttyACM0, 115200 baud, no chip erase"
if make --no-print-directory fuses BOARD=mega2560 BUILD="$mega" >"$tmp/o" 2>&1; then
	bad "make fuses BOARD=mega2560 through its bootloader is refused"
else
	grep -q "cannot write fuses" "$tmp/o" && ok "make fuses BOARD=mega2560 through its bootloader is refused" \
		|| bad "make fuses BOARD=mega2560 through its bootloader is refused"
fi
fusem() { mkm fuses PROGRAMMER=usbasp | sed -n "s/.*-U $FUSE:w:\(0x[0-9A-Fa-f]*\):m.*/\1/p"; }
FUSE=lfuse; ml=$(fusem); FUSE=hfuse; mh=$(fusem); FUSE=efuse; me=$(fusem)
echo "     mega2560 fuses (ISP): lfuse=$ml hfuse=$mh efuse=$me"
mkm fuses PROGRAMMER=usbasp | grep -q -- "avrdude -p m2560 -c usbasp -P usb" \
	&& ok "make fuses BOARD=mega2560 PROGRAMMER=usbasp: part m2560" || bad "make fuses BOARD=mega2560 PROGRAMMER=usbasp: part m2560"
[ -n "$ml" ] && [ "$((ml & 0x3F))" -eq 63 ] && [ "$(bit "$ml" 7)" = 1 ] \
	&& ok "mega2560 lfuse $ml: 8-16 MHz crystal (the Arduino's), slow rising power, no clock division" \
	|| bad "mega2560 lfuse $ml: 8-16 MHz crystal (the Arduino's), slow rising power, no clock division"
[ -n "$mh" ] && [ "$(bit "$mh" 5)" = 0 ] && [ "$(bit "$mh" 6)$(bit "$mh" 7)" = 11 ] && [ "$(bit "$mh" 3)" = 0 ] \
	&& [ "$((mh & 7))" -eq 0 ] \
	&& ok "mega2560 hfuse $mh: SPI on, JTAG and OCD off, EEPROM kept, reset into the 4096-word boot section" \
	|| bad "mega2560 hfuse $mh: SPI on, JTAG and OCD off, EEPROM kept, reset into the 4096-word boot section"
[ -n "$me" ] && [ "$((me & 7))" -eq 4 ] && ok "mega2560 efuse $me: brown-out at 4.3 V" \
	|| bad "mega2560 efuse $me: brown-out at 4.3 V"
hex_image_check "mega2560 robot.hex" "$mega/avr/robot.hex" "$mega/avr/robot.elf"
if make --no-print-directory -n BOARD=nosuchboard >"$tmp/o" 2>&1; then
	bad "an unknown BOARD is refused"
else
	grep -q "use one of atmega128 mega2560" "$tmp/o" && ok "an unknown BOARD is refused, with the list" \
		|| bad "an unknown BOARD is refused, with the list"
fi
if avrdude -c dryrun/S 2>&1 | grep -q '^# dryrun$'; then
	check "avrdude dryrun: the mega2560's flash" avrdude -c dryrun -p m2560 -D -U "flash:w:$mega/avr/robot.hex:i"
fi

echo "summary: $passes passed, $fails failed"
[ "$fails" -eq 0 ]
