/*
 * cpu_tasks.h: the firmware's CPU time per task, counted in simavr cycle by cycle (robotsim
 * --cpu-tasks, make bench).
 *
 * Every instruction's cycles go to the function it ran in, every cycle asleep to idle (the
 * board steps the core one instruction at a time and reports each step: simboard_on_step()).
 * Nothing is sampled and no cycle timer is armed, so the run is the very run made without
 * --cpu-tasks, cycle for cycle. Each function belongs to a task by its source file (local
 * functions follow their file's symbol in the symbol table) or by its module prefix (global
 * ones), and the interrupt vectors by their numbers (include/board.h, BOARD_VECTOR_*,
 * names them by role):
 *   sonar   the ranging: sonar_*, ir_*, fusion_*, their files, TIMER3 capture and compare,
 *           the ADC (the infrared rangers)
 *   speed   motor_*, odometry_*, motor*.c, odometry.c, INT4/INT5 (the encoders)
 *   nav     nav_*, fuzzy_*, sup_*, approach_*, nav*.c, fuzzy*, supervisor.c, approach.c
 *   link    cmd_*, link_*, telemetry_*, uart_*, settings_*, their files, USART1, EE_READY
 *   main    main.c (the loop itself)
 *   tick    clock_*, clock_avr.c, TIMER0 compare (the 1 kHz tick)
 *   shared  fixmath (fx_*) and the C library (libgcc's multiply and divide, mem*): called
 *           by several tasks, not split between them
 *   other   anything else
 * A share is (cycles in the task) / (all cycles), so the shares and the idle share add up
 * to 100 %, and the awake shares together are robotsim's cpu_load_pct (the same cycles).
 */
#ifndef CPU_TASKS_H
#define CPU_TASKS_H

#include <stdint.h>

typedef enum {
	CPU_TASK_SONAR,
	CPU_TASK_SPEED,
	CPU_TASK_NAV,
	CPU_TASK_LINK,
	CPU_TASK_MAIN,
	CPU_TASK_TICK,
	CPU_TASK_SHARED,
	CPU_TASK_OTHER,
	CPU_TASK_COUNT
} cpu_task_t;

typedef struct {
	uint32_t addr, size; /* flash bytes */
	uint8_t task;
	char name[40]; /* the symbol's name (cut to fit) */
} cpu_func_t;

typedef struct {
	cpu_func_t *func; /* sorted by address */
	int n_func;
	uint8_t *task_at; /* the task of each flash word below n_words: a step's lookup */
	uint32_t n_words;
	uint64_t cycles[CPU_TASK_COUNT]; /* awake, by task */
	uint64_t asleep, total;          /* cycles */
} cpu_tasks_t;

/* Reads the functions of the AVR ELF at path; 0, or -1 (message on stderr). */
int cpu_tasks_load(cpu_tasks_t *c, const char *path);

/* The task of the function at flash byte address pc (CPU_TASK_OTHER when none). */
cpu_task_t cpu_tasks_of(const cpu_tasks_t *c, uint32_t pc);

/* The task a function belongs to, by its name and its source file's (NULL: a global). */
cpu_task_t cpu_tasks_classify(const char *name, const char *file);

/* The function named name (NULL when the ELF has none). */
const cpu_func_t *cpu_tasks_find(const cpu_tasks_t *c, const char *name);

/* Counts one step of the core: awake cycles at flash byte address pc, and asleep ones. */
void cpu_tasks_count(cpu_tasks_t *c, uint32_t pc, uint64_t awake, uint64_t asleep);

/* Short lower-case name of a task ("sonar", "speed", ...). */
const char *cpu_tasks_name(cpu_task_t t);

/* Frees what cpu_tasks_load() allocated. */
void cpu_tasks_free(cpu_tasks_t *c);

#endif
