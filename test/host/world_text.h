/* world_text: world files as strings, for the tests of the parser and the writer. */
#ifndef WORLD_TEXT_H
#define WORLD_TEXT_H

#include <stddef.h>

#include "world/world.h"

/* Parses text as the world file "t.world" into *w: world_parse()'s status, with err[0] = 0
 * or the message. */
int world_text_parse(world_t *w, const char *text, char *err, size_t errlen);
/* w as world_write() writes it (comment may be NULL), in a string the caller frees; NULL
 * when it could not be written. */
char *world_text_write(const world_t *w, const char *comment);

#endif
