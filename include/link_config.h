/*
 * link_config.h: tunables of the command link (src/link/): buffer sizes, line length,
 * telemetry rate. Units beside each; #ifndef defaults, override with -D.
 *
 * RAM: the UART rings (UART_RX_SIZE + UART_TX_SIZE), the parser's line (CMD_LINE_MAX + 1)
 * and its state are static; the firmware builds replies, events and telemetry lines straight
 * in the TX ring (uart_text_begin), so they need no buffer of their own. The baud rate is in
 * board.h (LINK_BAUD).
 */
#ifndef LINK_CONFIG_H
#define LINK_CONFIG_H

/* Receive ring (bytes, a power of two, <= 128). At 38400 baud a byte arrives every 260 µs:
 * 64 bytes cover a main loop that does not read for 16 ms. */
#ifndef UART_RX_SIZE
#define UART_RX_SIZE 64
#endif

/* A line damaged by lost input is dropped up to its '\n', or up to a pause of this long
 * (ms, 1..255) with nothing received, when its '\n' was lost too: the next line then
 * starts clean. Longer than the gaps inside a line from a program or a Bluetooth module
 * (tens of ms), so that a damaged line is not cut in two. */
#ifndef UART_RESYNC_IDLE_MS
#define UART_RESYNC_IDLE_MS 100u
#endif

/* Transmit ring (bytes): 256, indexed by a wrapping uint8_t (255 usable). The main loop
 * sends a telemetry line only when the ring has room for it and the widest reply besides,
 * and executes a command only when its widest reply fits (the line waits in the RX ring
 * until then), so no reply is ever dropped; a realistic telemetry line (<= 162 characters)
 * and the widest reply fit together. */
#ifndef UART_TX_SIZE
#define UART_TX_SIZE 256
#endif

/* Longest command line (characters, not counting "\r" and "\n"). Longer lines are refused
 * whole ("err line-too-long") and the parser resynchronises at the next "\n". */
#ifndef CMD_LINE_MAX
#define CMD_LINE_MAX 48
#endif

/* Longest reply, with its NUL: `status` at its widest is 85 characters. The room a command
 * needs in the TX ring before it is executed (the reply and its "\r\n" fit in it). */
#ifndef CMD_REPLY_MAX
#define CMD_REPLY_MAX 88
#endif

/* Longest telemetry line, with "\r\n" and NUL (a buffer for telemetry_format()). */
#ifndef TELEMETRY_LINE_MAX
#define TELEMETRY_LINE_MAX 200
#endif

/* What the `goal` and `pose` commands take (cm): a goal tolerance of LINK_GOAL_TOL_MIN_CM
 * to LINK_GOAL_TOL_MAX_CM, coordinates up to LINK_COORD_MAX_CM either way (the parser,
 * src/link/cmd.c; and robotsim, which checks a world against them before the run). */
#define LINK_GOAL_TOL_MIN_CM 1
#define LINK_GOAL_TOL_MAX_CM 200
#define LINK_COORD_MAX_CM    10000

/* Telemetry rate: default at boot and the highest `telemetry HZ` accepts (lines/s). A full
 * line is ~170 bytes, 44 ms at 38400 baud: 10 Hz uses 45 % of the link. */
#ifndef TELEMETRY_DEFAULT_HZ
#define TELEMETRY_DEFAULT_HZ 0
#endif
#ifndef TELEMETRY_MAX_HZ
#define TELEMETRY_MAX_HZ 10
#endif

#if (UART_RX_SIZE & (UART_RX_SIZE - 1)) || UART_RX_SIZE > 128 || UART_RX_SIZE < 8
#error "link_config.h: UART_RX_SIZE must be a power of two, 8..128"
#endif
#if UART_RESYNC_IDLE_MS < 1 || UART_RESYNC_IDLE_MS > 255
#error "link_config.h: UART_RESYNC_IDLE_MS is 1..255 ms"
#endif
#if UART_TX_SIZE != 256
#error "link_config.h: UART_TX_SIZE is 256 (the ring is indexed by a wrapping uint8_t)"
#endif
#if CMD_LINE_MAX > 120 || CMD_REPLY_MAX > 255 || TELEMETRY_LINE_MAX > 255
#error "link_config.h: line and reply buffers are indexed by uint8_t"
#endif

#endif
