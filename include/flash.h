/*
 * flash.h: const tables that live in program memory on the AVR and in plain memory on the
 * host, with no pgm_read_*() calls in portable code.
 *
 * avr-gcc's __flash address space (GNU C, -std=gnu99) makes the compiler emit LPM for every
 * read through a FLASH-qualified object or pointer; on the host the qualifier vanishes.
 *   static const FLASH uint8_t table[] = { ... };   const FLASH struct x *p = &table[i];
 */
#ifndef FLASH_H
#define FLASH_H

#if defined(__AVR__)
#define FLASH __flash
#else
#define FLASH
#endif

#endif
