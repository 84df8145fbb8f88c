/* LD_PRELOAD shim for tests/alloc_per_step.sh: counts malloc calls and
 * writes the count to $MALLOC_COUNT_OUT.<pid> at exit. */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <unistd.h>

static atomic_long calls;
static void* (*real_malloc)(size_t);

void* malloc(size_t size) {
  if (!real_malloc) real_malloc = (void* (*)(size_t))dlsym(RTLD_NEXT, "malloc");
  atomic_fetch_add(&calls, 1);
  return real_malloc(size);
}

__attribute__((destructor)) static void report(void) {
  const char* out = getenv("MALLOC_COUNT_OUT");
  if (!out) return;
  char name[512];
  snprintf(name, sizeof name, "%s.%d", out, (int)getpid());
  FILE* f = fopen(name, "w");
  if (!f) return;
  fprintf(f, "%ld\n", (long)atomic_load(&calls));
  fclose(f);
}
