/* world_text: see world_text.h. */
#include "world_text.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int world_text_parse(world_t *w, const char *text, char *err, size_t errlen)
{
	err[0] = '\0';
	return world_parse(w, "t.world", text, strlen(text), err, errlen);
}

char *world_text_write(const world_t *w, const char *comment)
{
	char *text = NULL;
	size_t len = 0;
	FILE *f = open_memstream(&text, &len);
	if (!f)
		return NULL;
	int bad = world_write(f, w, comment) != 0;
	if (fclose(f) != 0 || bad) {
		free(text);
		return NULL;
	}
	return text;
}
