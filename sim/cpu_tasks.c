/*
 * cpu_tasks.c: the CPU time per task of cpu_tasks.h.
 */
#include "cpu_tasks.h"

#include "board.h"

#include <fcntl.h>
#include <gelf.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static const char *const names[CPU_TASK_COUNT] = {
	"sonar", "speed", "nav", "link", "main", "tick", "shared", "other",
};

const char *cpu_tasks_name(cpu_task_t t)
{
	return (unsigned)t < CPU_TASK_COUNT ? names[t] : "?";
}

static int starts(const char *s, const char *prefix)
{
	return strncmp(s, prefix, strlen(prefix)) == 0;
}

/* The interrupt vectors, by avr-libc's number (__vector_N), as the board header names them
 * by role; any other vector is "other". */
static cpu_task_t vector_task(int n)
{
	switch (n) {
	case BOARD_VECTOR_ENC_L:
	case BOARD_VECTOR_ENC_R:
		return CPU_TASK_SPEED; /* the encoders */
	case BOARD_VECTOR_TICK:
		return CPU_TASK_TICK;
	case BOARD_VECTOR_IR_ADC:
	case BOARD_VECTOR_SONAR_CAPTURE:
	case BOARD_VECTOR_SONAR_COMPARE:
		return CPU_TASK_SONAR; /* the ranging: sonar timer, infrared ADC */
	case BOARD_VECTOR_EEPROM_READY:
	case BOARD_VECTOR_LINK_RX:
	case BOARD_VECTOR_LINK_UDRE:
		return CPU_TASK_LINK; /* the link and a settings save */
	default:
		return CPU_TASK_OTHER;
	}
}

static cpu_task_t by_file(const char *f)
{
	if (strstr(f, "sonar") || starts(f, "ir") || strstr(f, "fusion"))
		return CPU_TASK_SONAR; /* the ranging: sonars, infrared rangers, their fusion */
	if (strstr(f, "motor") || strstr(f, "odometry"))
		return CPU_TASK_SPEED;
	if (strstr(f, "nav") || strstr(f, "fuzzy") || strstr(f, "supervisor") || strstr(f, "approach"))
		return CPU_TASK_NAV;
	if (strstr(f, "cmd") || strstr(f, "link") || strstr(f, "telemetry") || strstr(f, "uart") ||
	    strstr(f, "settings"))
		return CPU_TASK_LINK;
	if (strcmp(f, "main.c") == 0)
		return CPU_TASK_MAIN;
	if (strstr(f, "clock"))
		return CPU_TASK_TICK;
	if (strstr(f, "fixmath") || f[0] == '_' || starts(f, "lib"))
		return CPU_TASK_SHARED; /* libgcc's objects are named _mulsi3.o and the like */
	return CPU_TASK_OTHER;
}

cpu_task_t cpu_tasks_classify(const char *name, const char *file)
{
	if (starts(name, "__vector_"))
		return vector_task(atoi(name + 9));
	if (file)
		return by_file(file);
	static const struct {
		const char *prefix;
		cpu_task_t task;
	} prefixes[] = {
		{ "nav_", CPU_TASK_NAV },        { "fuzzy_", CPU_TASK_NAV },
		{ "sup_", CPU_TASK_NAV },        { "approach_", CPU_TASK_NAV },
		{ "ir_", CPU_TASK_SONAR },       { "fusion_", CPU_TASK_SONAR },
		{ "sonar_", CPU_TASK_SONAR },    { "motor_", CPU_TASK_SPEED },
		{ "odometry_", CPU_TASK_SPEED }, { "cmd_", CPU_TASK_LINK },
		{ "link_", CPU_TASK_LINK },      { "telemetry_", CPU_TASK_LINK },
		{ "uart_", CPU_TASK_LINK },      { "settings_", CPU_TASK_LINK },
		{ "clock_", CPU_TASK_TICK },     { "fx_", CPU_TASK_SHARED },
		{ "__", CPU_TASK_SHARED },       { "mem", CPU_TASK_SHARED },
		{ "str", CPU_TASK_SHARED },      { "eeprom_", CPU_TASK_LINK },
	};
	for (size_t i = 0; i < sizeof prefixes / sizeof prefixes[0]; i++)
		if (starts(name, prefixes[i].prefix))
			return prefixes[i].task;
	if (strcmp(name, "main") == 0)
		return CPU_TASK_MAIN;
	return CPU_TASK_OTHER;
}

static int by_addr(const void *a, const void *b)
{
	const cpu_func_t *x = a, *y = b;
	return (x->addr > y->addr) - (x->addr < y->addr);
}

/* A function: C's are typed STT_FUNC; libgcc's assembly routines (multiply, divide) are
 * untyped, sized symbols in an executable section. PROGMEM tables are objects: not code. */
static int is_code(Elf *e, const GElf_Sym *s)
{
	int type = GELF_ST_TYPE(s->st_info);
	if (type == STT_FUNC)
		return 1;
	if (type != STT_NOTYPE || s->st_shndx == SHN_UNDEF || s->st_shndx >= SHN_LORESERVE)
		return 0;
	GElf_Shdr sh;
	Elf_Scn *scn = elf_getscn(e, s->st_shndx);
	return scn && gelf_getshdr(scn, &sh) && (sh.sh_flags & SHF_EXECINSTR);
}

/* The task of every flash word up to the end of the last function, looked up once here so
 * that counting a step is an index (every instruction of the run is counted). */
static int fill_task_table(cpu_tasks_t *c)
{
	uint32_t end = 0;
	for (int i = 0; i < c->n_func; i++)
		if (c->func[i].addr + c->func[i].size > end)
			end = c->func[i].addr + c->func[i].size;
	c->n_words = (end + 1u) / 2u;
	c->task_at = malloc(c->n_words ? c->n_words : 1u);
	if (!c->task_at)
		return -1;
	for (uint32_t w = 0; w < c->n_words; w++)
		c->task_at[w] = (uint8_t)cpu_tasks_of(c, 2u * w);
	return 0;
}

int cpu_tasks_load(cpu_tasks_t *c, const char *path)
{
	memset(c, 0, sizeof *c);
	if (elf_version(EV_CURRENT) == EV_NONE)
		return -1;
	int fd = open(path, O_RDONLY);
	if (fd < 0) {
		fprintf(stderr, "robotsim: --cpu-tasks: cannot open %s\n", path);
		return -1;
	}
	Elf *e = elf_begin(fd, ELF_C_READ, NULL);
	Elf_Scn *scn = NULL;
	int rc = -1;
	while (e && (scn = elf_nextscn(e, scn)) != NULL) {
		GElf_Shdr sh;
		if (!gelf_getshdr(scn, &sh) || sh.sh_type != SHT_SYMTAB)
			continue;
		Elf_Data *d = elf_getdata(scn, NULL);
		size_t n = sh.sh_entsize ? sh.sh_size / sh.sh_entsize : 0;
		c->func = calloc(n ? n : 1, sizeof *c->func);
		if (!d || !c->func)
			break;
		const char *file = NULL;
		for (size_t i = 0; i < n; i++) {
			GElf_Sym s;
			if (!gelf_getsym(d, (int)i, &s))
				continue;
			const char *name = elf_strptr(e, sh.sh_link, s.st_name);
			if (!name)
				continue;
			if (GELF_ST_TYPE(s.st_info) == STT_FILE) {
				file = name;
				continue;
			}
			if (s.st_size == 0 || !is_code(e, &s))
				continue;
			cpu_func_t *f = &c->func[c->n_func++];
			f->addr = (uint32_t)s.st_value;
			f->size = (uint32_t)s.st_size;
			snprintf(f->name, sizeof f->name, "%s", name);
			f->task = (uint8_t)cpu_tasks_classify(
					name, GELF_ST_BIND(s.st_info) == STB_LOCAL ? file : NULL);
		}
		qsort(c->func, (size_t)c->n_func, sizeof *c->func, by_addr);
		rc = fill_task_table(c);
		break;
	}
	if (rc != 0)
		fprintf(stderr, "robotsim: --cpu-tasks: %s in %s\n",
		        scn ? "cannot read the symbol table" : "no symbol table", path);
	if (e)
		elf_end(e);
	close(fd);
	return rc;
}

cpu_task_t cpu_tasks_of(const cpu_tasks_t *c, uint32_t pc)
{
	int lo = 0, hi = c->n_func - 1;
	while (lo <= hi) {
		int mid = (lo + hi) / 2;
		const cpu_func_t *f = &c->func[mid];
		if (pc < f->addr)
			hi = mid - 1;
		else if (pc >= f->addr + f->size)
			lo = mid + 1;
		else
			return (cpu_task_t)f->task;
	}
	return CPU_TASK_OTHER;
}

const cpu_func_t *cpu_tasks_find(const cpu_tasks_t *c, const char *name)
{
	for (int i = 0; i < c->n_func; i++)
		if (strcmp(c->func[i].name, name) == 0)
			return &c->func[i];
	return NULL;
}

void cpu_tasks_count(cpu_tasks_t *c, uint32_t pc, uint64_t awake, uint64_t asleep)
{
	uint32_t w = pc / 2u;
	cpu_task_t t = c->task_at && w < c->n_words ? (cpu_task_t)c->task_at[w] : cpu_tasks_of(c, pc);
	c->cycles[t] += awake;
	c->asleep += asleep;
	c->total += awake + asleep;
}

void cpu_tasks_free(cpu_tasks_t *c)
{
	free(c->func);
	free(c->task_at);
	c->func = NULL;
	c->task_at = NULL;
	c->n_func = 0;
	c->n_words = 0;
}
