/*
 * pins.h: the robot's one pin map, read by the firmware and by the simulator.
 *
 * Each signal is a port letter (a bare token, A..G) and a bit. The firmware turns them into
 * registers with pins_avr.h (PORT_REG(PIN_ECHO_PORT) is PORTE); the simulator turns them into
 * simavr IRQs with PINS_PORT_CHAR(PIN_ECHO_PORT) == 'E'. Change a pin here and both follow.
 *
 * ATmega128 (TQFP-64) at 16 MHz. Constraints behind the choices:
 *  - Input capture exists only on ICP1 (PD4) and ICP3 (PE7). The echo mux feeds ICP3, so
 *    Timer3 is the sonar's timebase and Timer1 is free for the motor PWM (OC1A/OC1B).
 *  - Only INT4..INT7 (PE4..PE7) can interrupt on any edge; INT7 shares PE7 with ICP3, so the
 *    encoders' A channels use INT4/INT5 and are decoded 2x (both edges of A, B read as level).
 *  - ISP programming uses PE0/PE1, which are also USART0, so the command link is on USART1
 *    (PD2/PD3) and a Bluetooth module can stay connected while the board is programmed.
 *  - JTAG is fused off (README, "Fuses"), which frees PORTF for expansion (ADC inputs).
 *
 * Wiring table (README.md has the same table for builders):
 *   signal              pin   ATmega128 function   connects to
 *   sonar trigger 0..4  PA0-4 GPIO out             HC-SR04 TRIG of sensor 0..4 (right..left)
 *   echo mux select A   PC0   GPIO out             74HC151 S0
 *   echo mux select B   PC1   GPIO out             74HC151 S1
 *   echo mux select C   PC2   GPIO out             74HC151 S2
 *   echo (mux Y)        PE7   ICP3                 74HC151 Y; D0..D4 = ECHO of sensor 0..4
 *   left  motor enable  PB5   OC1A (PWM)           L298N ENA
 *   left  motor IN1/IN2 PC4/5 GPIO out             L298N IN1 / IN2
 *   right motor enable  PB6   OC1B (PWM)           L298N ENB
 *   right motor IN3/IN4 PC6/7 GPIO out             L298N IN3 / IN4
 *   left  encoder A / B PE4 / PD6  INT4 / GPIO in  left wheel encoder channel A / B
 *   right encoder A / B PE5 / PD7  INT5 / GPIO in  right wheel encoder channel A / B
 *   link RX / TX        PD2 / PD3  USART1          serial or Bluetooth module TX / RX
 *   status LED          PB0   GPIO out             LED + resistor to GND
 *   infrared 0..2       PF0-2 ADC0-2               Sharp GP2Y0A21 Vo of ranger 0..2 (right..left)
 */
#ifndef PINS_H
#define PINS_H

/* Port letter token -> character, for the simulator: PINS_PORT_CHAR(E) == 'E'. */
#define PINS_STR_(x) #x
#define PINS_STR(x) PINS_STR_(x)
#define PINS_PORT_CHAR(port) (PINS_STR(port)[0])

/* ---- Sonar: five HC-SR04, index 0..4 = bearing -60, -30, 0, +30, +60 degrees ---------- */
#define SONAR_COUNT             5
#define PIN_SONAR_TRIG_PORT     A     /* trigger of sensor i on bit PIN_SONAR_TRIG_BIT0 + i */
#define PIN_SONAR_TRIG_BIT0     0
#define PIN_MUX_SEL_PORT        C     /* 74HC151 select S0..S2 on bits PIN_MUX_SEL_BIT0 + 0..2 */
#define PIN_MUX_SEL_BIT0        0
#define MUX_CHANNEL_OF_SONAR(i) (i)   /* mux input D<n> wired to sensor i's ECHO */
#define PIN_ECHO_PORT           E     /* mux output Y, ICP3 */
#define PIN_ECHO_BIT            7

/* ---- Motors: L298N-style H-bridge, one PWM enable and two direction inputs per side ---- */
#define PIN_MOTOR_L_EN_PORT     B     /* OC1A */
#define PIN_MOTOR_L_EN_BIT      5
#define PIN_MOTOR_R_EN_PORT     B     /* OC1B */
#define PIN_MOTOR_R_EN_BIT      6
#define PIN_MOTOR_DIR_PORT      C     /* IN1, IN2 (left), IN3, IN4 (right) */
#define PIN_MOTOR_L_IN1_BIT     4
#define PIN_MOTOR_L_IN2_BIT     5
#define PIN_MOTOR_R_IN1_BIT     6     /* L298N IN3 */
#define PIN_MOTOR_R_IN2_BIT     7     /* L298N IN4 */

/* ---- Wheel encoders: A on an any-edge external interrupt, B read as a level ---------- */
#define PIN_ENC_L_A_PORT        E     /* INT4 */
#define PIN_ENC_L_A_BIT         4
#define PIN_ENC_L_B_PORT        D
#define PIN_ENC_L_B_BIT         6
#define PIN_ENC_R_A_PORT        E     /* INT5 */
#define PIN_ENC_R_A_BIT         5
#define PIN_ENC_R_B_PORT        D
#define PIN_ENC_R_B_BIT         7
#define ENC_L_INT_NUM           4     /* external interrupt numbers of the A channels */
#define ENC_R_INT_NUM           5

/* ---- Command link: USART1, 38400 8N1 ---------------------------------------------------- */
#define LINK_USART_NUM          1     /* simavr: AVR_IOCTL_UART_GETIRQ('0' + LINK_USART_NUM) */
#define LINK_BAUD               38400UL

/* ---- Infrared rangers: Sharp GP2Y0A21 outputs on ADC inputs (ir_config.h: how many) ----
 * Ranger k's output on PF(PIN_IR_ADC_CH0 + k), ADC channel PIN_IR_ADC_CH0 + k; PF0-PF3 are
 * free whatever the JTAG fuse (JTAG uses PF4-PF7). */
#define PIN_IR_PORT             F
#define PIN_IR_ADC_CH0          0

/* ---- Status LED ---------------------------------------------------------------------- */
#define PIN_LED_PORT            B
#define PIN_LED_BIT             0

#endif
