/*
 * board/megaavr_shared.h: what the ATmega128 and the ATmega2560 have alike, pins and
 * peripherals: Timer1's compare outputs OC1A/OC1B (PB5/PB6) for the motor PWM, INT4/INT5
 * (PE4/PE5) for the encoders, USART1 (PD2/PD3) for the link, the ADC. Included by a board
 * file where its fixed pins go; a board whose chip differs in one of them defines that pin
 * and role itself instead.
 */
#ifndef BOARD_H
#error "include board.h, not board/megaavr_shared.h"
#endif
#ifndef BOARD_MEGAAVR_SHARED_H
#define BOARD_MEGAAVR_SHARED_H

/* ==== Pins the chip fixes, at the same place on both chips ============================== */

/* Motor enables: Timer1's compare outputs OC1A = PB5 (left) and OC1B = PB6 (right). */
#define PIN_MOTOR_L_EN_PORT B
#define PIN_MOTOR_L_EN_BIT  5
#define PIN_MOTOR_R_EN_PORT B
#define PIN_MOTOR_R_EN_BIT  6

/* Encoder A channels: any-edge external interrupts INT4 = PE4 and INT5 = PE5 (INTn is PEn). */
#define PIN_ENC_L_A_PORT    E
#define PIN_ENC_L_A_BIT     4
#define PIN_ENC_R_A_PORT    E
#define PIN_ENC_R_A_BIT     5
#define ENC_L_INT_NUM       4 /* external interrupt numbers of the A channels */
#define ENC_R_INT_NUM       5

/* Command link: USART1, RXD1 = PD2, TXD1 = PD3; 38400 8N1. */
#define LINK_USART_NUM      1 /* simavr: AVR_IOCTL_UART_GETIRQ('0' + LINK_USART_NUM) */
#define PIN_LINK_RX_PORT    D
#define PIN_LINK_RX_BIT     2
#define LINK_BAUD           38400UL

/* These are the chip's: another pin means another peripheral (and its part below). */
#if PIN_MOTOR_L_EN_BIT != 5 || PIN_MOTOR_R_EN_BIT != 6
#error "board: the motor enables are OC1A (PB5) and OC1B (PB6)"
#endif
#if ENC_L_INT_NUM < 4 || ENC_L_INT_NUM > 7 || ENC_R_INT_NUM < 4 || ENC_R_INT_NUM > 7
#error "board: the encoder A channels need any-edge interrupts: INT4..INT7"
#endif
#if PIN_ENC_L_A_BIT != ENC_L_INT_NUM || PIN_ENC_R_A_BIT != ENC_R_INT_NUM
#error "board: INTn is pin PEn: the A channels' bits must equal their interrupt numbers"
#endif
#if LINK_USART_NUM != 1 || PIN_LINK_RX_BIT != 2
#error "board: the link is USART1, RXD1 = PD2"
#endif

/* ==== Peripherals by role alike on both chips (AVR build) ================================ */
#ifdef __AVR__
#include <avr/io.h>

/* Motor PWM: Timer1, 10-bit fast PWM on OC1A (left enable) and OC1B (right enable). */
#define PWM_TIMER_CONTROL_A     TCCR1A
#define PWM_TIMER_CONTROL_B     TCCR1B
#define PWM_LEFT_OCR            OCR1A
#define PWM_RIGHT_OCR           OCR1B
#define PWM_LEFT_CONNECT        (1 << COM1A1) /* in PWM_TIMER_CONTROL_A: non-inverting */
#define PWM_RIGHT_CONNECT       (1 << COM1B1)
#define PWM_TIMER_MODE_A        ((1 << WGM11) | (1 << WGM10)) /* fast PWM 10-bit: */
#define PWM_TIMER_MODE_B        (1 << WGM12)                  /* WGM13:0 = 0111 */
#define PWM_TIMER_CLOCK_DIV1    (1 << CS10)                   /* in PWM_TIMER_CONTROL_B */

/* Encoders: INT4/INT5. Their sense bits are a pair per interrupt in EICRB (INT4..INT7). */
#define ENC_INT_MASK            EIMSK
#define ENC_INT_FLAGS           EIFR
#define ENC_INT_SENSE           EICRB
#define ENC_INT_SENSE_SHIFT(n)  (2 * ((n)-4))
#define ENC_L_vect              INT4_vect
#define ENC_R_vect              INT5_vect

/* Command link: USART1. */
#define LINK_UBRRH              UBRR1H
#define LINK_UBRRL              UBRR1L
#define LINK_UCSRA              UCSR1A
#define LINK_UCSRB              UCSR1B
#define LINK_UCSRC              UCSR1C
#define LINK_UDR                UDR1
#define LINK_DOR                DOR1   /* in LINK_UCSRA: data overrun */
#define LINK_U2X                U2X1   /* in LINK_UCSRA: double speed */
#define LINK_FE                 FE1    /* in LINK_UCSRA: framing error */
#define LINK_RXCIE              RXCIE1 /* in LINK_UCSRB */
#define LINK_UDRIE              UDRIE1
#define LINK_RXEN               RXEN1
#define LINK_TXEN               TXEN1
#define LINK_UCSZ1              UCSZ11 /* in LINK_UCSRC: character size */
#define LINK_UCSZ0              UCSZ10
#define LINK_RX_vect            USART1_RX_vect
#define LINK_UDRE_vect          USART1_UDRE_vect

/* Infrared rangers: the ADC, internal 2.56 V reference (REFS1:0 = 11 on both chips),
 * left-adjusted (ADCH is the 8-bit code), F_CPU / 128. On the ATmega2560 ADCSRB's MUX5
 * stays 0 (its reset value): ADMUX alone selects ADC0..ADC7. */
#define IR_ADC_MUX              ADMUX
#define IR_ADC_CONTROL          ADCSRA
#define IR_ADC_RESULT_HIGH      ADCH
#define IR_ADC_MUX_CHANNEL_MASK 0x07u /* ADMUX's channel bits for ADC0..ADC7 */
#define IR_ADC_REFERENCE_2V56   ((1 << REFS1) | (1 << REFS0))
#define IR_ADC_LEFT_ADJUST      (1 << ADLAR)
#define IR_ADC_ENABLE           (1 << ADEN)
#define IR_ADC_INT_ENABLE       (1 << ADIE)
#define IR_ADC_CLOCK_DIV128     ((1 << ADPS2) | (1 << ADPS1) | (1 << ADPS0))
#define IR_ADC_START            (1 << ADSC)
#define IR_ADC_vect             ADC_vect
#endif /* __AVR__ */

#endif
