# w3d - build, test and run.  Every output goes under $(BUILD) (build/).
#
#   make            engine library, server, w3d and w3d-render: needs only the
#                   packages of `tools/deps.sh run` (a compiler, libev,
#                   libssh)
#   make run        install those packages (as root), build, serve telnet on
#                   port $(PORT) and SSH on $(SSH_PORT) (make run PORT=N
#                   SSH_PORT=M); Ctrl-C stops it, exit 0
#   make play       install those packages (as root), build, play in this
#                   terminal on the built-in map (make play ARGS='--map F')
#   make check      unit, integration and end-to-end tests (they and the
#                   benchmark programs need the packages of `deps.sh all`)
#   make test       check, then all of it again built with ASan + UBSan
#   make bench      the benchmarks of docs/benchmarks.md (bench-load: the
#                   load runs alone)
#   make fuzz       libFuzzer targets (clang) for a set time each
#   make screenshots  docs/screenshot-LOOK.png of every look, from a real
#                   xterm under Xvfb (tools/screenshots.sh; not in make test)

BUILD    ?= build
CC       ?= cc
CFLAGS   ?= -O2 -g
PORT     ?= 2323
SSH_PORT ?= 2222
# SAN=1 builds everything with AddressSanitizer + UndefinedBehaviorSanitizer.
ifeq ($(SAN),1)
SANFLAGS := -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
endif
# TSAN=1 builds with ThreadSanitizer instead (make test-tsan: clang).
ifeq ($(TSAN),1)
SANFLAGS := -fsanitize=thread -fno-omit-frame-pointer
endif
W3D_CFLAGS := -std=c11 -Wall -Wextra -Werror -D_POSIX_C_SOURCE=200809L \
	-Iinclude -Iterminal -Iplay -Iserver -Ilocal -MMD -MP
ALL_CFLAGS  = $(W3D_CFLAGS) $(CFLAGS) $(SANFLAGS)
ALL_LDFLAGS = $(LDFLAGS) $(SANFLAGS)

# libssh (the SSH way in): its pkg-config file comes with libssh-dev.
SSH_LIBS = $(shell pkg-config --libs libssh 2>/dev/null || echo -lssh)
# Only what a test or benchmark links asks for these (expanded when used).
# The tests' SSH client is libssh's client side (tests/lib/tclient.c).
TEST_LIBS = $(shell pkg-config --libs criterion vterm 2>/dev/null || echo -lcriterion -lvterm) -lgmp $(SSH_LIBS)
VTERM_LIBS = $(shell pkg-config --libs vterm 2>/dev/null || echo -lvterm)
CURSES_LIBS = $(shell pkg-config --libs ncursesw 2>/dev/null || echo -lncursesw)

# --- sources --------------------------------------------------------------
ENGINE_SRC  := $(wildcard engine/*.c)
TERM_SRC    := $(wildcard terminal/*.c)
PLAY_SRC    := $(wildcard play/*.c)
NET_SRC     := $(wildcard server/telnet.c server/proxy.c server/pool.c)
SERVER_SRC  := $(filter-out $(NET_SRC),$(wildcard server/*.c))
LOCAL_SRC   := $(wildcard local/*.c)
TESTLIB_SRC := $(wildcard tests/lib/*.c)
UNIT_SRC    := $(wildcard tests/unit/*.c)
INTEG_SRC   := $(wildcard tests/integration/*.c)
BENCH_SRC   := $(filter-out bench/loadgen.c,$(wildcard bench/*.c))

obj = $(patsubst %.c,$(BUILD)/obj/%.o,$(1))

LIBW3D    := $(BUILD)/libw3d.a
LIBTERM   := $(BUILD)/libw3dterm.a
LIBPLAY   := $(BUILD)/libw3dplay.a
LIBNET    := $(BUILD)/libw3dnet.a
RENDER    := $(BUILD)/w3d-render
SERVER    := $(BUILD)/w3d-server
LOCAL     := $(BUILD)/w3d
BENCH     := $(BUILD)/w3d-bench
LOADGEN   := $(BUILD)/w3d-loadgen

# `make` builds these and nothing that needs a test package (libvterm,
# Criterion, GMP): the benchmark programs are built by bench, test-bench
# and the integration tests.
PROGRAMS := $(LIBW3D) $(LIBTERM) $(LIBPLAY) $(LIBNET) \
	$(if $(wildcard tools/w3d-render.c),$(RENDER)) \
	$(if $(SERVER_SRC),$(SERVER)) $(if $(LOCAL_SRC),$(LOCAL))
BENCH_PROGRAMS := $(if $(BENCH_SRC),$(BENCH)) \
	$(if $(wildcard bench/loadgen.c),$(LOADGEN))

.SECONDARY:
.PHONY: all run play deps golden test check test-unit test-integration test-e2e test-san test-tsan \
	bench bench-load test-bench fuzz test-fuzz test-valgrind screenshots clean
all: $(PROGRAMS)

# --- the engine -------------------------------------------------------------
# The built-in map is maps/default.map, turned into a C string at build time
# so that the file stays the one source of truth.
$(BUILD)/gen/default_map.c: maps/default.map
	@mkdir -p $(@D)
	{ echo '/* Generated from maps/default.map by the Makefile. Do not edit. */'; \
	  echo '#include "w3d/map.h"'; \
	  echo 'static const char text[] ='; \
	  sed -e 's/\\/\\\\/g' -e 's/"/\\"/g' -e 's/^/    "/' -e 's/$$/\\n"/' $<; \
	  echo '    ;'; \
	  echo 'const char *map_default_text(size_t *len)'; \
	  echo '{'; echo '    *len = sizeof text - 1;'; echo '    return text;'; echo '}'; \
	} > $@

ENGINE_OBJ := $(call obj,$(ENGINE_SRC)) $(BUILD)/obj/gen/default_map.o
$(LIBW3D): $(ENGINE_OBJ)
	rm -f $@; $(AR) rcs $@ $^

$(BUILD)/obj/gen/default_map.o: $(BUILD)/gen/default_map.c
	@mkdir -p $(@D)
	$(CC) $(ALL_CFLAGS) -c -o $@ $<

# --- the terminal: key decoder, frame encoder, capabilities (pure) ---------
$(LIBTERM): $(call obj,$(TERM_SRC))
	rm -f $@; $(AR) rcs $@ $^

# --- a player's session, wired to no transport (pure) ----------------------
$(LIBPLAY): $(call obj,$(PLAY_SRC))
	rm -f $@; $(AR) rcs $@ $^

# --- the server's pure modules (telnet, PROXY header) ------------------------
$(LIBNET): $(call obj,$(NET_SRC))
	rm -f $@; $(AR) rcs $@ $^

# --- programs ---------------------------------------------------------------
$(RENDER): $(call obj,tools/w3d-render.c) $(LIBTERM) $(LIBW3D)
	$(CC) $(ALL_LDFLAGS) -o $@ $^ -lm

$(SERVER): $(call obj,$(SERVER_SRC)) $(LIBNET) $(LIBPLAY) $(LIBTERM) $(LIBW3D)
	$(CC) $(ALL_LDFLAGS) -o $@ $^ $(SSH_LIBS) -lev -lm -pthread

# The local program: the session, the terminal modules and the engine,
# never the server's code.
$(LOCAL): $(call obj,$(LOCAL_SRC)) $(LIBPLAY) $(LIBTERM) $(LIBW3D)
	$(CC) $(ALL_LDFLAGS) -o $@ $^ -lev -lm

# w3d-bench may use the tests' exact ray reference, libvterm screen and
# key-timing simulation; its byte benchmark has ncurses as a peer.
$(BENCH): $(call obj,$(BENCH_SRC)) $(BUILD)/obj/tests/lib/ref_ray.o \
	  $(BUILD)/obj/tests/lib/vt.o $(BUILD)/obj/tests/lib/holdsim.o \
	  $(BUILD)/obj/tests/lib/hud_ref.o $(BUILD)/obj/tests/lib/crowd.o \
	  $(LIBNET) $(LIBPLAY) $(LIBTERM) $(LIBW3D)
	$(CC) $(ALL_LDFLAGS) -o $@ $^ $(VTERM_LIBS) $(CURSES_LIBS) -lgmp -lev -lm \
	  -pthread

$(LOADGEN): $(call obj,bench/loadgen.c bench/common.c)
	$(CC) $(ALL_LDFLAGS) -o $@ $^ -lev -lm

$(BUILD)/obj/%.o: %.c
	@mkdir -p $(@D)
	$(CC) $(ALL_CFLAGS) -c -o $@ $<

# --- tests ------------------------------------------------------------------
# Each tests/unit/NAME.c and tests/integration/NAME.c is its own Criterion
# program $(BUILD)/tests/.../NAME, linked with the helpers of tests/lib/.
UNIT_BINS  := $(patsubst %.c,$(BUILD)/%,$(UNIT_SRC))
INTEG_BINS := $(patsubst %.c,$(BUILD)/%,$(INTEG_SRC))
TESTLIB_OBJ := $(call obj,$(TESTLIB_SRC))

$(BUILD)/tests/%: $(BUILD)/obj/tests/%.o $(TESTLIB_OBJ) $(LIBNET) $(LIBPLAY) \
		$(LIBTERM) $(LIBW3D)
	@mkdir -p $(@D)
	$(CC) $(ALL_LDFLAGS) -o $@ $(filter %.o,$^) $(filter %.a,$^) $(TEST_LIBS) -lev \
	  -lm -pthread

# The LD_PRELOAD shims the integration tests run the server with
# (tests/preload/: small kernel send buffers).  Built without sanitizers:
# they are loaded into a server that may have them.
PRELOAD_SRC := $(wildcard tests/preload/*.c)
PRELOADS    := $(patsubst tests/%.c,$(BUILD)/tests/%.so,$(PRELOAD_SRC))

$(BUILD)/tests/preload/%.so: tests/preload/%.c
	@mkdir -p $(@D)
	$(CC) -std=c11 -Wall -Wextra -Werror $(CFLAGS) -fPIC -shared -o $@ $< -ldl

# The log's and the SSH module's unit tests link those server modules,
# the terminal's the local program's pure choices.
$(BUILD)/tests/unit/test_log: $(call obj,server/log.c)
$(BUILD)/tests/unit/test_ssh: $(call obj,server/ssh.c)
$(BUILD)/tests/unit/test_tty: $(call obj,local/tty.c)

# `make test` = the suite (check), then the suite again under sanitizers.
test: check test-san

check: all $(if $(UNIT_SRC),test-unit) $(if $(INTEG_SRC),test-integration) test-e2e \
	test-fuzz test-bench $(if $(filter 1,$(SAN)),,test-valgrind)

test-unit: $(UNIT_BINS) $(RENDER)
	@for t in $(UNIT_BINS); do echo "unit: $$t"; \
	  W3D_BUILD=$(BUILD) $$t --jobs 2 || exit 1; done

# test_cli runs every program, the benchmark ones too.
test-integration: $(INTEG_BINS) $(PRELOADS) all $(BENCH_PROGRAMS)
	@for t in $(INTEG_BINS); do echo "integration: $$t"; \
	  W3D_BUILD=$(BUILD) $$t --jobs 2 || exit 1; done

test-e2e: all
	@for t in $(wildcard tests/e2e/*.sh); do \
	  echo "e2e: $$t"; W3D_BUILD=$(BUILD) sh $$t || exit 1; done

# The frame threads under ThreadSanitizer (clang): w3d-bench threads
# --smoke (the crowd's frames on 1 and 2 workers; Criterion does not start
# under TSan: its arena), then 20 turning clients and 2 probes of
# w3d-loadgen against a server of --threads 2 for 5 s.  A race makes the
# program exit 66 (TSan's report in $(BUILD)/tsan/server.* or bench.*),
# and the target fails.  Not part of `make test`: a separate build with
# another compiler, about 30 s, then 10-15 s a run.
TSAN_BUILD := $(BUILD)/tsan
test-tsan: $(LOADGEN)
	$(MAKE) --no-print-directory TSAN=1 CC=clang BUILD=$(TSAN_BUILD) \
	  CFLAGS='-O1 -g' $(TSAN_BUILD)/w3d-server \
	  $(TSAN_BUILD)/w3d-bench
	rm -f $(TSAN_BUILD)/server.* $(TSAN_BUILD)/bench.*
	TSAN_OPTIONS="exitcode=66 log_path=$(TSAN_BUILD)/bench" \
	  $(TSAN_BUILD)/w3d-bench threads --smoke > $(TSAN_BUILD)/bench.txt
	TSAN_OPTIONS="exitcode=66 log_path=$(CURDIR)/$(TSAN_BUILD)/server" \
	  $(LOADGEN) --server $(TSAN_BUILD)/w3d-server --threads 2 \
	  --clients 20 --mix 100,0,0,0 --seconds 5 --probes 2 --no-pin \
	  > $(TSAN_BUILD)/loadgen.txt || \
	  { cat $(TSAN_BUILD)/loadgen.txt $(TSAN_BUILD)/server.* 2>/dev/null; \
	    exit 1; }
	@! ls $(TSAN_BUILD)/server.* $(TSAN_BUILD)/bench.[0-9]* 2>/dev/null
	@echo "test-tsan: no data race reported"

test-san:
	$(MAKE) --no-print-directory SAN=1 BUILD=$(BUILD)/san CFLAGS='-O1 -g' check

# --- benchmarks ---------------------------------------------------------------
# `make bench` runs every benchmark at full size (a few minutes) and writes
# the sources of the figures in docs/benchmarks.md: docs/bench-*.csv and the
# plots docs/bench-rays.png and docs/bench-load.png; the printed tables go to
# $(BUILD)/bench/*.txt.  The load test uses maps/big.map: the built-in map
# has 832 floor cells, fewer than 1000 players need.  Its clients are 256
# look terminals (--look 256, half blocks) in the mixed series and in the
# all-turning one, which also runs in each other look of LOAD_LOOKS (the
# look column of the CSV tells them apart).  `make test-bench` (part of
# `make check`) runs each at smoke size, a few seconds in all: it asserts
# nothing about speed, but fails if a program or a libvterm check fails
# (or a load client gets the wrong look, or no probe sees its key).
LOAD_CLIENTS ?= 1 10 100 500 1000
LOAD_TURN    ?= 100 500 1000
LOAD_LOOKS   ?= 256 seed
LOAD_SECONDS ?= 10
BENCH_OUT    := $(BUILD)/bench
LOAD_RUN      = $(LOADGEN) --server $(SERVER) --map maps/big.map \
	--seconds $(LOAD_SECONDS) --csv docs/bench-load.csv

bench: $(BENCH) $(LOADGEN) $(SERVER)
	@mkdir -p $(BENCH_OUT)
	$(BENCH) rays --csv docs/bench-rays.csv > $(BENCH_OUT)/rays.txt; \
	  s=$$?; cat $(BENCH_OUT)/rays.txt; test $$s = 0
	gnuplot -e "csv='docs/bench-rays.csv'; out='docs/bench-rays.png'" bench/rays.gp
	$(BENCH) frame --csv docs/bench-frame.csv > $(BENCH_OUT)/frame.txt; \
	  s=$$?; cat $(BENCH_OUT)/frame.txt; test $$s = 0
	$(BENCH) wire --csv docs/bench-wire.csv > $(BENCH_OUT)/wire.txt; \
	  s=$$?; cat $(BENCH_OUT)/wire.txt; test $$s = 0
	$(BENCH) hold --csv docs/bench-hold.csv > $(BENCH_OUT)/hold.txt; \
	  s=$$?; cat $(BENCH_OUT)/hold.txt; test $$s = 0
	$(MAKE) --no-print-directory bench-load

# The load runs alone (section 4 of docs/benchmarks.md), a few minutes.
bench-load: $(LOADGEN) $(SERVER)
	@mkdir -p $(BENCH_OUT)
	rm -f docs/bench-load.csv $(BENCH_OUT)/load.txt
	for n in $(LOAD_CLIENTS); do \
	  $(LOAD_RUN) --clients $$n --label mix >> $(BENCH_OUT)/load.txt || exit 1; done; \
	for n in $(LOAD_TURN); do for l in $(LOAD_LOOKS); do \
	  $(LOAD_RUN) --clients $$n --mix 100,0,0,0 --look $$l --label turn \
	    >> $(BENCH_OUT)/load.txt || exit 1; done; done; \
	cat $(BENCH_OUT)/load.txt
	gnuplot -e "csv='docs/bench-load.csv'; out='docs/bench-load.png'" bench/load.gp

test-bench: $(BENCH) $(LOADGEN) $(SERVER)
	@echo "bench: smoke runs (figures not checked) into $(BUILD)/bench-smoke.txt"
	@{ $(BENCH) rays --smoke && $(BENCH) frame --smoke && \
	   $(BENCH) wire --smoke && $(BENCH) hold --smoke && \
	   $(BENCH) dda --smoke && $(BENCH) encode --smoke && \
	   $(BENCH) bots --smoke && $(BENCH) hud --smoke && \
	   $(BENCH) threads --smoke && \
	   $(LOADGEN) --server $(SERVER) --clients 5 --seconds 2 && \
	   $(LOADGEN) --server $(SERVER) --clients 2 --seconds 1 --probes 2 \
	     --look seed; \
	 } > $(BUILD)/bench-smoke.txt 2>&1 || \
	 { cat $(BUILD)/bench-smoke.txt; echo "bench: a smoke run FAILED"; exit 1; }

# --- fuzzing ------------------------------------------------------------------
# tests/fuzz/fuzz_NAME.c is a libFuzzer target.  `make fuzz` builds each with
# clang -fsanitize=fuzzer,address,undefined and runs it for FUZZ_SECONDS,
# starting from the seed corpus tests/fuzz/corpus/NAME/ and the regression
# inputs tests/fuzz/regress/NAME/; new inputs go to $(BUILD)/fuzz/corpus/NAME/
# and a crash to $(BUILD)/fuzz/NAME-crash-*: copy it into tests/fuzz/regress/NAME/.
# `make test` (test-fuzz) replays the stored inputs plus FUZZ_REPLAY_RANDOM
# deterministic random ones through the same targets, built without libFuzzer
# by the normal compiler (see tests/fuzz/replay.c).
FUZZ_CC      ?= clang
FUZZ_SECONDS ?= 60
FUZZ_JOBS    ?= 1
FUZZ_REPLAY_RANDOM ?= 5000
FUZZ_NAMES   := telnet map encode proxy lineedit session
FUZZ_SRC_telnet := server/telnet.c terminal/keys.c
FUZZ_SRC_lineedit := terminal/lineedit.c terminal/keys.c
FUZZ_SRC_map    := engine/map.c $(BUILD)/gen/default_map.c
FUZZ_SRC_encode := terminal/encode.c engine/frame.c
FUZZ_SRC_proxy  := server/proxy.c
FUZZ_SRC_session := play/session.c play/news.c $(wildcard engine/*.c) \
	terminal/keys.c terminal/lineedit.c terminal/encode.c terminal/caps.c \
	$(BUILD)/gen/default_map.c
FUZZ_ARGS_telnet := -max_len=4096 -dict=tests/fuzz/telnet.dict
FUZZ_ARGS_map    := -max_len=16384 -dict=tests/fuzz/map.dict
FUZZ_ARGS_encode := -max_len=8192
FUZZ_ARGS_proxy  := -max_len=2048 -dict=tests/fuzz/proxy.dict
FUZZ_ARGS_lineedit := -max_len=2048 -dict=tests/fuzz/lineedit.dict
FUZZ_ARGS_session := -max_len=4096 -dict=tests/fuzz/lineedit.dict
# The encoder target runs without comparison tracing: it would cost three
# quarters of the time, and its input is frame contents, not magic values.
FUZZ_CFLAGS_encode := -fno-sanitize-coverage=trace-cmp
FUZZ_CFLAGS := -std=c11 -Wall -Wextra -Werror -D_POSIX_C_SOURCE=200809L \
	-Iinclude -Iterminal -Iserver -Iplay -O1 -g -fno-omit-frame-pointer \
	-fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all
FUZZ_BINS   := $(patsubst %,$(BUILD)/fuzz/fuzz-%,$(FUZZ_NAMES))
REPLAY_BINS := $(patsubst %,$(BUILD)/replay/%,$(FUZZ_NAMES))

.SECONDEXPANSION:
$(BUILD)/fuzz/fuzz-%: tests/fuzz/fuzz_%.c tests/fuzz/fuzz.h $$(FUZZ_SRC_$$*) \
		$(wildcard include/w3d/*.h terminal/*.h server/*.h)
	@mkdir -p $(@D)
	$(FUZZ_CC) $(FUZZ_CFLAGS) $(FUZZ_CFLAGS_$*) -o $@ $(filter %.c,$^) -lm

$(BUILD)/replay/%: $(BUILD)/obj/tests/fuzz/fuzz_%.o $(BUILD)/obj/tests/fuzz/replay.o \
		$(LIBNET) $(LIBPLAY) $(LIBTERM) $(LIBW3D)
	@mkdir -p $(@D)
	$(CC) $(ALL_LDFLAGS) -o $@ $^ -lm

fuzz: $(FUZZ_BINS)
	@for t in $(FUZZ_NAMES); do \
	  mkdir -p $(BUILD)/fuzz/corpus/$$t tests/fuzz/regress/$$t; \
	  echo "fuzz: $$t for $(FUZZ_SECONDS) s"; \
	  $(BUILD)/fuzz/fuzz-$$t $(FUZZ_ARGS_$$t) -max_total_time=$(FUZZ_SECONDS) \
	    $(if $(filter-out 1,$(FUZZ_JOBS)),-jobs=$(FUZZ_JOBS) -workers=$(FUZZ_JOBS)) \
	    -print_final_stats=1 \
	    -artifact_prefix=$(BUILD)/fuzz/$$t- \
	    $(BUILD)/fuzz/corpus/$$t tests/fuzz/corpus/$$t tests/fuzz/regress/$$t \
	    || { echo "fuzz: $$t found a crash: see $(BUILD)/fuzz/$$t-*"; exit 1; }; \
	done

test-fuzz: $(REPLAY_BINS)
	@for t in $(FUZZ_NAMES); do echo "fuzz replay: $$t"; \
	  $(BUILD)/replay/$$t -r $(FUZZ_REPLAY_RANDOM) tests/fuzz/corpus/$$t \
	    tests/fuzz/regress/$$t || exit 1; done

# --- valgrind ---------------------------------------------------------------
# tests/valgrind/test_valgrind*.c run build/w3d-server under valgrind through
# short scenarios (telnet, SSH); any memcheck error or leak fails them.  In the normal build
# only (a sanitizer build cannot run under valgrind).
VALGRIND_BINS := $(patsubst %.c,$(BUILD)/%,$(wildcard tests/valgrind/*.c))

test-valgrind: $(VALGRIND_BINS) all
	@for t in $(VALGRIND_BINS); do echo "valgrind: $$t"; \
	  W3D_BUILD=$(BUILD) $$t || exit 1; done

# Remake the golden frames of tests/golden/ from the flags on their first
# line, after a change to what the renderer should draw (then look at them).
# That includes the colour looks' look-*.txt (made with --cells); the
# view-*.view files are the seed look's frames at b35be7a, kept as history
# (tests/unit/test_looks.c), and never remade.
golden: $(RENDER)
	@for f in tests/golden/*.txt; do \
	  a=$$(head -n 1 $$f | sed 's/^args: //'); \
	  { echo "args: $$a"; $(RENDER) $$a; } > $$f.new && mv $$f.new $$f; done

# --- screenshots ---------------------------------------------------------------
# Each look in Debian's xterm under an Xvfb of its own, telnet inside, the
# server on a free loopback port with the map SHOTS_MAP: PNGs into docs/
# for the README.  Installs its packages as root (tools/deps.sh screenshots).
SHOTS_MAP ?= maps/materials.map

screenshots:
	@sh tools/deps.sh screenshots
	@$(MAKE) --no-print-directory $(SERVER)
	MAP=$(SHOTS_MAP) OUT=docs sh tools/screenshots.sh $(SERVER)

# --- running ------------------------------------------------------------------
# Packages: `run` needs only the server's (compiler, libev); the tests,
# fuzzers and benchmarks want the rest (tools/deps.sh lists both).
# tools/run.sh turns Ctrl-C into a SIGINT for the server alone: make itself
# would otherwise get the terminal's SIGINT too and fail (see the script).
deps:
	@sh tools/deps.sh all

run:
	@sh tools/deps.sh run
	@$(MAKE) --no-print-directory $(SERVER)
	@sh tools/run.sh $(SERVER) --port $(PORT) --ssh-port $(SSH_PORT)

# w3d needs no run.sh: in raw mode Ctrl-C is a key (it quits the game), so
# make gets no SIGINT; Ctrl-Z stops the whole job, make too, until fg.
play:
	@sh tools/deps.sh run
	@$(MAKE) --no-print-directory $(LOCAL)
	@$(LOCAL) $(ARGS)

clean:
	rm -rf $(BUILD)

-include $(shell find $(BUILD)/obj -name '*.d' 2>/dev/null)
