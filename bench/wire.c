/* wire.c - placeholder, written next. */
#include "bench.h"
int bench_wire(const struct bench_args *args) { (void)args; return 0; }
