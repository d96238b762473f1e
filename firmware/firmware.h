/*
 * firmware.h: settings of the robot's main program (firmware/main.c). Module tunables live
 * with their modules (sonar_config.h, motor_config.h, nav_config.h, link_config.h).
 */
#ifndef FIRMWARE_H
#define FIRMWARE_H

#include <avr/wdt.h>

#define FIRMWARE_VERSION "1.0"

/* A stalled main loop is reset after this (WDTO_120MS: 0.12 s typical at 5 V; the
 * ATmega128's watchdog oscillator varies with supply and temperature, so the worst case is
 * still well inside 250 ms). */
#ifndef WATCHDOG_TIMEOUT
#define WATCHDOG_TIMEOUT WDTO_120MS
#endif

/* A control step runs on every fresh sonar result (every 20 ms with the default slots) and
 * at least this often, so that a robot whose sensors all fall silent still stops. */
#ifndef CONTROL_MAX_PERIOD_MS
#define CONTROL_MAX_PERIOD_MS 60u
#endif

/* The navigation starts once every sensor has given its first verdict (a filtered reading,
 * dead or stuck: about 0.3 s after boot with the default slots and filter), and no later
 * than this, ms after boot; a sensor that has none by then counts as faulty. Before, the
 * navigation would see every sensor as unknown and report a fault at boot. */
#ifndef SONAR_FIRST_VERDICT_MS
#define SONAR_FIRST_VERDICT_MS 1000u
#endif

#endif
