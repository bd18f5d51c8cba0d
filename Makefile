# SPDX-License-Identifier: Apache-2.0
# SPDX-FileCopyrightText: 2026 The scourwatch authors
# scourwatch: top-level build.
#
# Layout (see README.md): one static library per folder (drivers -> libdrv.a, dsp -> libdsp.a,
# sim -> libsim.a, daemon/lib -> libscd.a), programs that are thin mains over them (daemon/scourd,
# daemon/analyze, sim/bridge-sim.c), scour-analyze's plotting module (PLOT_MODULE below), and
# tests that link the libraries directly. Every library comes from pkg-config; the Debian
# packages the project needs are listed once, in DEB_PACKAGES below, and installed by
# `make deps`.
#
# Targets: all, deps, check, check-parallel, check-asan, check-ubsan, fuzz, bench, format,
# format-check, lint, demo, install, clean.  Build directory: BUILD (default build/); sanitizer
# builds use their own.

BUILD      ?= build
PREFIX     ?= /usr/local
DESTDIR    ?=
CC         ?= cc
FUZZ_TIME  ?= 60

# The one list of Debian packages (build, test, demo, benchmarks, the qemu vcan guest; the
# Debian packaging and its test in a fresh Debian 12 root, make deb and make deb-test).
# libopenblas0-serial becomes libblas.so.3 and liblapack.so.3 (Debian's alternatives; we link
# -lblas -llapack as usual): 3x faster modal projection than the reference BLAS, and
# single-threaded, so no BLAS thread competes with scourd's CAN loop.
DEB_PACKAGES := build-essential pkg-config clang libclang-rt-14-dev libfuzzer-14-dev \
	clang-format clang-tidy cppcheck valgrind file \
	libfftw3-dev liblapacke-dev liblapack-dev libblas-dev libopenblas0-serial \
	libmosquitto-dev libsystemd-dev \
	libinih-dev libjansson-dev libcmocka-dev libplplot-dev plplot-driver-cairo \
	mosquitto mosquitto-clients can-utils systemd python3-numpy python3-scipy \
	qemu-system-x86 busybox-static xz-utils iproute2 openssl kmod time man-db procps bc \
	debhelper dpkg-dev devscripts fakeroot lintian mmdebstrap python3-paho-mqtt \
	python3-jinja2

PKG_LIBS := fftw3 lapacke libmosquitto libsystemd inih jansson cmocka plplot

# PKG_CONFIG: a cross build passes the target's (aarch64-linux-gnu-pkg-config, say).
PKG_CONFIG ?= pkg-config
PKG_CFLAGS := $(shell $(PKG_CONFIG) --cflags $(PKG_LIBS) 2>/dev/null)
PKG_LDLIBS := $(shell $(PKG_CONFIG) --libs $(PKG_LIBS) 2>/dev/null) -llapack -lblas -lm
# One missing library empties every flag above (pkg-config answers for all or none): name it,
# unless the goal installs or needs no library (deps; demo runs deps first, then make again).
PKG_MISSING := $(strip $(foreach p,$(PKG_LIBS),$(if $(shell $(PKG_CONFIG) --exists $(p) 2>/dev/null && echo y),,$(p))))
NO_PKG_GOALS := deps deps-arm64 demo clean format format-check spdx spdx-check
ifneq ($(PKG_MISSING),)
ifneq ($(if $(MAKECMDGOALS),$(filter-out $(NO_PKG_GOALS),$(MAKECMDGOALS)),all),)
$(error $(PKG_CONFIG) finds no $(PKG_MISSING): `make deps` (as root) installs the Debian packages)
endif
endif

# CPPFLAGS, CFLAGS and LDFLAGS come from the environment or the command line (a package build
# passes dpkg-buildflags': -D_FORTIFY_SOURCE=2, -fstack-protector-strong, relro, now). Warnings
# are errors only when asked, WERROR=1 (the project's CI, .ci/run): a newer compiler's new
# warning must not break a user's or a distribution's build.
WERROR    ?=
WARN      := -Wall -Wextra $(if $(filter 1 yes,$(WERROR)),-Werror)
CFLAGS    ?= -O2 -g
ALL_CFLAGS = -std=c11 -D_GNU_SOURCE $(WARN) $(CPPFLAGS) $(CFLAGS) $(EXTRA_CFLAGS) -I. \
	$(PKG_CFLAGS) -MMD -MP
# --as-needed: every program, test and module records only the shared libraries it calls, of
# the one PKG_LDLIBS list (scourd no PLplot or cmocka, scour-analyze no libmosquitto, libsystemd
# or PLplot: each shared library costs every start of the program its loading). Debian's gcc
# does it by default, but not with -fsanitize, and clang not at all.
ALL_LDFLAGS = -Wl,--as-needed $(LDFLAGS) $(EXTRA_LDFLAGS)

# Library folders and the prefix of each. A folder may use only the folders listed after it in
# its DEPS_ entry; tests, benchmarks and fuzzers named <kind>_<prefix>_*.c link exactly the
# libraries of their prefix, so a test of dsp proves that dsp needs nothing else of ours.
LIB_DIRS := daemon/lib sim drivers dsp
LIBNAME_daemon/lib := scd
LIBNAME_sim     := sim
LIBNAME_drivers := drv
LIBNAME_dsp     := dsp
DEPS_scd := daemon/lib drivers dsp
DEPS_sim := sim drivers
DEPS_drv := drivers
DEPS_dsp := dsp
# "all": studies and end-to-end checks that drive the simulator and the daemon's libraries
# together (tests/bench/bench_all_*.c, tests/unit/test_all_*.c).
DEPS_all := daemon/lib sim drivers dsp

# Programs: name = main source and the prefix whose libraries it links. A program is built only
# once its main exists. Files named <dir>/<program>-*.c belong to that program only (its
# subcommands, say), not to the folder's library.
PROG_MAIN_bridge-sim    := sim/bridge-sim.c
PROG_MAIN_scourd        := daemon/scourd/scourd.c
PROG_MAIN_scour-analyze := daemon/analyze/scour-analyze.c
PROG_PFX_bridge-sim     := sim
PROG_PFX_scourd         := scd
PROG_PFX_scour-analyze  := scd
PROG_NAMES := bridge-sim scourd scour-analyze
prog_extra = $(filter-out $(PLOT_SRCS),$(wildcard $(dir $(PROG_MAIN_$(1)))$(1)-*.c))
PROG_SRCS  := $(foreach p,$(PROG_NAMES),$(PROG_MAIN_$(p)) $(call prog_extra,$(p)))
PROGS      := $(foreach p,$(PROG_NAMES),$(if $(wildcard $(PROG_MAIN_$(p))),$(BUILD)/bin/$(p)))

# scour-analyze's figures (daemon/analyze/scour-analyze.h, "the plotting module"): a shared
# object linked against PLplot that the program loads (dlopen) only when a plot is asked for,
# so that PLplot's tree of shared libraries is not loaded by every run. PLOT_MODULE is its path
# below the prefix, the one place it is said: built as $(BUILD)/$(PLOT_MODULE), installed as
# $(PREFIX)/$(PLOT_MODULE), and found by the program from its own directory's parent (BUILD/bin
# or PREFIX/bin). The module calls sa_plot_device and the decision's class names in the
# program, which exports its symbols for it (--export-dynamic).
PLOT_MODULE := lib/scourwatch/scour-analyze-plot.so
PLOT_SRCS   := $(addprefix daemon/analyze/scour-analyze-,plot.c windows.c layout.c)
PLOT_OBJS   := $(patsubst %.c,$(BUILD)/obj/%.o,$(PLOT_SRCS))
PROG_LDFLAGS_scour-analyze := -Wl,--export-dynamic
PLOT_DEFS   := -DSA_PLOT_MODULE='"$(PLOT_MODULE)"'

lib_srcs = $(filter-out $(PROG_SRCS),$(wildcard $(1)/*.c))
lib_file = $(if $(call lib_srcs,$(1)),$(BUILD)/lib/lib$(LIBNAME_$(1)).a)
LIBS := $(foreach d,$(LIB_DIRS),$(call lib_file,$(d)))
# libs_of PREFIX: the archives a program or test of that prefix links, in link order.
libs_of = $(foreach d,$(DEPS_$(1)),$(call lib_file,$(d)))
# pfx_of FILE: tests/unit/test_dsp_welch.c -> dsp
pfx_of = $(word 2,$(subst _, ,$(basename $(notdir $(1)))))

UNIT_SRCS  := $(wildcard tests/unit/test_*.c)
UNIT_BINS  := $(patsubst tests/unit/%.c,$(BUILD)/tests/%,$(UNIT_SRCS))
BENCH_SRCS := $(wildcard tests/bench/bench_*.c)
BENCH_BINS := $(patsubst tests/bench/%.c,$(BUILD)/bench/%,$(BENCH_SRCS))
FUZZ_SRCS  := $(wildcard tests/fuzz/fuzz_*.c)
FUZZ_BINS  := $(patsubst tests/fuzz/%.c,$(BUILD)/fuzz/%,$(FUZZ_SRCS))

SRC_DIRS := $(sort $(LIB_DIRS) $(foreach p,$(PROG_NAMES),$(patsubst %/,%,$(dir $(PROG_MAIN_$(p))))))
# (tests/bench/detection_pools.c: the detection studies' common part, included by them, not a
# program; formatted and linted with them)
ALL_SRCS := $(foreach d,$(SRC_DIRS),$(wildcard $(d)/*.c)) $(UNIT_SRCS) $(BENCH_SRCS) \
	$(wildcard tests/bench/detection_*.c) $(FUZZ_SRCS)
ALL_HDRS := $(foreach d,$(SRC_DIRS),$(wildcard $(d)/*.h)) $(wildcard tests/*/*.h)

.PHONY: all deps check check-parallel check-unit check-asan check-ubsan check-sanitizers fuzz \
	fuzz-build gen-config bench format \
	format-check lint demo install clean
.DELETE_ON_ERROR:

all: $(LIBS) $(PROGS) $(BUILD)/$(PLOT_MODULE) $(UNIT_BINS) $(BENCH_BINS)

# the three programs alone (a package build)
.PHONY: programs
programs: $(PROGS)

# ---- objects, libraries, programs --------------------------------------------------------
$(BUILD)/obj/%.o: %.c
	@mkdir -p $(dir $@)
	$(CC) $(ALL_CFLAGS) -c $< -o $@

define lib_rule
$(BUILD)/lib/lib$(LIBNAME_$(1)).a: $(patsubst %.c,$(BUILD)/obj/%.o,$(call lib_srcs,$(1)))
	@mkdir -p $$(dir $$@)
	rm -f $$@
	ar rcs $$@ $$^
endef
$(foreach d,$(LIB_DIRS),$(eval $(call lib_rule,$(d))))

define prog_rule
$(BUILD)/bin/$(1): $(patsubst %.c,$(BUILD)/obj/%.o,$(PROG_MAIN_$(1)) $(call prog_extra,$(1))) \
		$(call libs_of,$(PROG_PFX_$(1)))
	@mkdir -p $$(dir $$@)
	$(CC) $(ALL_CFLAGS) $(ALL_LDFLAGS) $(PROG_LDFLAGS_$(1)) $$^ $(PKG_LDLIBS) -o $$@
endef
$(foreach p,$(PROG_NAMES),$(eval $(call prog_rule,$(p))))

$(PLOT_OBJS): ALL_CFLAGS += -fPIC -fvisibility=hidden
$(BUILD)/obj/daemon/analyze/scour-analyze-module.o: ALL_CFLAGS += $(PLOT_DEFS)
$(BUILD)/$(PLOT_MODULE): $(PLOT_OBJS)
	@mkdir -p $(dir $@)
	$(CC) $(ALL_CFLAGS) $(ALL_LDFLAGS) -shared $^ $(PKG_LDLIBS) -o $@

# link_rule OUTPUT, SOURCE, EXTRA-LDFLAGS: one test, benchmark or fuzzer.
define link_rule
$(1): $(BUILD)/obj/$(2:.c=.o) $(call libs_of,$(call pfx_of,$(2)))
	@mkdir -p $$(dir $$@)
	$(CC) $(ALL_CFLAGS) $(ALL_LDFLAGS) $(3) $$^ $(PKG_LDLIBS) -o $$@
endef
$(foreach t,$(UNIT_SRCS),$(eval $(call link_rule,$(BUILD)/tests/$(basename $(notdir $(t))),$(t))))
$(foreach t,$(BENCH_SRCS),$(eval $(call link_rule,$(BUILD)/bench/$(basename $(notdir $(t))),$(t))))
FUZZ_LINK := -fsanitize=fuzzer,address,undefined
$(foreach t,$(FUZZ_SRCS),$(eval $(call link_rule,$(BUILD)/fuzz/$(basename $(notdir $(t))),$(t),$(FUZZ_LINK))))

-include $(shell find $(BUILD)/obj -name '*.d' 2>/dev/null)

# ---- dependencies --------------------------------------------------------------------------
deps:
	@missing=$$(for p in $(DEB_PACKAGES); do \
		dpkg-query -W -f='$${Status}\n' $$p 2>/dev/null | grep -q 'install ok installed' || echo $$p; \
	done); \
	if [ -n "$$missing" ]; then \
		echo "deps: installing:" $$missing; \
		apt-get update -q && DEBIAN_FRONTEND=noninteractive apt-get install -y -q \
			--no-install-recommends $$missing; \
	else echo "deps: all $(words $(DEB_PACKAGES)) Debian packages present"; fi

# ---- tests ---------------------------------------------------------------------------------
# tests/run-tests.sh runs every unit binary and every tests/integration/test_*.sh, reads their
# TAP output and ends with the line "N passed, N failed[, N skipped]".
check: all
	@BUILD=$(BUILD) tests/run-tests.sh

# The tests a package build runs (.debian/rules): those that need neither root, nor qemu, nor
# a download: every unit test and the end-to-end ones on loopback. The rest stay in make check.
PKG_INTEGRATION := test_e2e_replay test_sim_cli test_analyze_sim test_deb_version
.PHONY: check-package
check-package: $(PROGS) $(UNIT_BINS)
	@BUILD=$(BUILD) SCOURWATCH_INTEGRATION="$(PKG_INTEGRATION)" tests/run-tests.sh

# Two whole suites at once, each in a fresh clone of this checkout (tests/run-parallel.sh): no
# test may collide with another run on the same machine. PARALLEL_COPIES (default 2).
PARALLEL_COPIES ?= 2
check-parallel:
	@BUILD=$(BUILD) tests/run-parallel.sh $(PARALLEL_COPIES)

check-asan:
	$(MAKE) BUILD=build-asan EXTRA_CFLAGS="-fsanitize=address -fno-omit-frame-pointer" \
		EXTRA_LDFLAGS="-fsanitize=address" SCOURWATCH_SANITIZER=address check

check-ubsan:
	$(MAKE) BUILD=build-ubsan \
		EXTRA_CFLAGS="-fsanitize=undefined -fno-sanitize-recover=undefined" \
		EXTRA_LDFLAGS="-fsanitize=undefined" SCOURWATCH_SANITIZER=undefined check

# Both sanitizers in one build and one suite run (what CI runs: half the time of the two
# above, the same checks; ASan's leak checker reads tests/lsan.supp).
check-sanitizers:
	$(MAKE) BUILD=build-san \
		EXTRA_CFLAGS="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer" \
		EXTRA_LDFLAGS="-fsanitize=address,undefined" SCOURWATCH_SANITIZER=address check

# libFuzzer targets (clang): tests/fuzz/fuzz_*.c, each run for FUZZ_TIME seconds.
FUZZ_BUILD := build-fuzz
fuzz:
	$(MAKE) BUILD=$(FUZZ_BUILD) CC=clang \
		EXTRA_CFLAGS="-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined" \
		fuzz-build
	@tests/run-fuzz.sh $(FUZZ_BUILD) $(FUZZ_TIME)

fuzz-build: $(FUZZ_BINS)

# etc/scourd.conf and the key reference of scourd.conf(5) are generated from the config key
# table (daemon/lib/scd_config_table.c); test_scd_config_doc fails when they drift.
gen-config: $(BUILD)/tests/test_scd_config_doc
	SCOURWATCH_TOP=$(CURDIR) SCOURWATCH_REGEN=1 $(BUILD)/tests/test_scd_config_doc
	cp etc/scourd.conf tests/fuzz/corpus/fuzz_scd_config/shipped.conf

bench: all
	@BUILD=$(BUILD) tests/bench/run-bench.sh

# ---- style ---------------------------------------------------------------------------------
format:
	clang-format -i $(ALL_SRCS) $(ALL_HDRS)

format-check:
	clang-format --dry-run -Werror $(ALL_SRCS) $(ALL_HDRS)

lint:
	cppcheck --quiet --error-exitcode=1 --enable=warning,performance,portability \
		--inline-suppr --suppress=missingIncludeSystem -I. $(PLOT_DEFS) $(ALL_SRCS)
	clang-tidy --quiet $(filter-out tests/fuzz/%,$(ALL_SRCS)) -- -std=c11 -D_GNU_SOURCE -I. \
		$(PLOT_DEFS) $(PKG_CFLAGS)

# ---- demo ----------------------------------------------------------------------------------
demo: deps
	$(MAKE) all
	@BUILD=$(BUILD) tests/demo/demo.sh

clean:
	rm -rf build build-asan build-ubsan build-san build-fuzz build-arm64

# ---- install -------------------------------------------------------------------------------
# make install [PREFIX=/usr/local] [DESTDIR=]: the three programs, scour-analyze's plotting
# module (PREFIX/PLOT_MODULE, where the installed program looks), the shipped config, the
# systemd units, the man pages (uncompressed: man-db reads them either way, and Debian's
# dh_compress compresses what a package installs) and the documentation. The exact list of installed files
# is in the README, "Installation" (tests/integration/test_docs.sh checks it).
# The config always goes to /etc/scourd (the daemon's default -c path), whatever PREFIX is. A
# DESTDIR install (packaging) always writes it; a direct install (DESTDIR empty) keeps an existing
# /etc/scourd/scourd.conf (the operator's, with a commissioned bridge's settings) and says so.
# The units' ExecStart= and Documentation= paths are rewritten to PREFIX.
INSTALL     ?= install
MAN_PAGES_1 := daemon/analyze/scour-analyze.1 sim/bridge-sim.1
MAN_PAGES_5 := daemon/scourd/scourd.conf.5
MAN_PAGES_8 := daemon/scourd/scourd.8
UNITS       := systemd/scourd.service systemd/scourd@.service
DOCDIR      := $(PREFIX)/share/doc/scourwatch
UNITDIR     := $(PREFIX)/lib/systemd/system
INST_PROGS  := scourd scour-analyze bridge-sim
# The user's documentation: the README, the bridge model the simulator and the defaults rest on,
# the detection study that chose the defaults, the licence, the simulator's scenarios
# (bridge-sim --scenario) and bridge description files (bridge-sim --bridge). Man pages name
# installed paths as PREFIX/... in the source (the documentation directory
# PREFIX/share/doc/scourwatch, the plotting module); install writes the real prefix.
DOC_FILES   := README.md sim/bridge-model.md tests/bench/DETECTION.md etc/LICENSE
SCENARIOS   := $(wildcard sim/scenarios/*.scn)
BRIDGES     := $(wildcard sim/bridges/*.ini)

.PHONY: install uninstall
install: all
	$(INSTALL) -d -m 755 $(DESTDIR)$(PREFIX)/bin $(DESTDIR)/etc/scourd $(DESTDIR)$(UNITDIR) \
		$(DESTDIR)$(PREFIX)/share/man/man1 $(DESTDIR)$(PREFIX)/share/man/man5 \
		$(DESTDIR)$(PREFIX)/share/man/man8 $(DESTDIR)$(DOCDIR)
	$(INSTALL) -m 755 $(addprefix $(BUILD)/bin/,$(INST_PROGS)) $(DESTDIR)$(PREFIX)/bin/
	$(INSTALL) -d -m 755 $(DESTDIR)$(PREFIX)/$(dir $(PLOT_MODULE))
	$(INSTALL) -m 644 $(BUILD)/$(PLOT_MODULE) $(DESTDIR)$(PREFIX)/$(PLOT_MODULE)
	@if [ -z "$(DESTDIR)" ] && [ -e /etc/scourd/scourd.conf ]; then \
		echo "install: keeping the existing /etc/scourd/scourd.conf (shipped: etc/scourd.conf)"; \
	else \
		echo "$(INSTALL) -m 644 etc/scourd.conf $(DESTDIR)/etc/scourd/scourd.conf"; \
		$(INSTALL) -m 644 etc/scourd.conf $(DESTDIR)/etc/scourd/scourd.conf; \
	fi
	for u in $(UNITS); do \
		t="$(DESTDIR)$(UNITDIR)/$${u##*/}"; \
		sed -e 's,^\(ExecStart=\)[^ ]*/scourd\( \|$$\),\1$(PREFIX)/bin/scourd\2,' \
			-e 's|^\(Documentation=file://\)[^ ]*/share/doc/scourwatch/|\1$(DOCDIR)/|' \
			"$$u" >"$$t.tmp" && chmod 644 "$$t.tmp" && mv -f "$$t.tmp" "$$t" || \
			{ rm -f "$$t.tmp"; exit 1; }; \
	done
	@set -e; for m in $(MAN_PAGES_1) $(MAN_PAGES_5) $(MAN_PAGES_8); do \
		t="$(DESTDIR)$(PREFIX)/share/man/man$${m##*.}/$${m##*/}"; \
		echo "install $$m -> $$t"; \
		sed 's|PREFIX/|$(PREFIX)/|g' "$$m" >"$$t.tmp"; \
		chmod 644 "$$t.tmp"; mv -f "$$t.tmp" "$$t"; \
	done
	$(INSTALL) -m 644 $(DOC_FILES) $(DESTDIR)$(DOCDIR)/
	$(INSTALL) -d -m 755 $(DESTDIR)$(DOCDIR)/scenarios
	$(INSTALL) -m 644 $(SCENARIOS) $(DESTDIR)$(DOCDIR)/scenarios/
	$(INSTALL) -d -m 755 $(DESTDIR)$(DOCDIR)/bridges
	$(INSTALL) -m 644 $(BRIDGES) $(DESTDIR)$(DOCDIR)/bridges/
	@set -e; for f in etc/mosquitto/*; do \
		[ -f "$$f" ] || continue; \
		$(INSTALL) -d -m 755 $(DESTDIR)$(DOCDIR)/mosquitto; \
		echo "$(INSTALL) -m 644 $$f $(DESTDIR)$(DOCDIR)/mosquitto/"; \
		$(INSTALL) -m 644 "$$f" $(DESTDIR)$(DOCDIR)/mosquitto/; \
	done
	@set -e; for f in etc/dashboards/*; do \
		[ -f "$$f" ] || continue; \
		$(INSTALL) -d -m 755 $(DESTDIR)$(DOCDIR)/dashboards; \
		echo "$(INSTALL) -m 644 $$f $(DESTDIR)$(DOCDIR)/dashboards/"; \
		$(INSTALL) -m 644 "$$f" $(DESTDIR)$(DOCDIR)/dashboards/; \
	done

# Removes what install installed; keeps /etc/scourd/scourd.conf (the operator's) and the state.
uninstall:
	rm -f $(addprefix $(DESTDIR)$(PREFIX)/bin/,$(INST_PROGS))
	rm -f $(DESTDIR)$(PREFIX)/$(PLOT_MODULE)
	rmdir $(DESTDIR)$(PREFIX)/$(dir $(PLOT_MODULE)) 2>/dev/null || true
	rm -f $(addprefix $(DESTDIR)$(UNITDIR)/,$(notdir $(UNITS)))
	rm -f $(addprefix $(DESTDIR)$(PREFIX)/share/man/man1/,$(notdir $(MAN_PAGES_1)))
	rm -f $(addprefix $(DESTDIR)$(PREFIX)/share/man/man5/,$(notdir $(MAN_PAGES_5)))
	rm -f $(addprefix $(DESTDIR)$(PREFIX)/share/man/man8/,$(notdir $(MAN_PAGES_8)))
	rm -rf $(DESTDIR)$(DOCDIR)

# ---- licence -------------------------------------------------------------------------------
# SPDX headers (README "Licence"): `make spdx` adds the missing ones, `make spdx-check` lists
# the files without one (tests/integration/test_spdx.sh fails on them).
.PHONY: spdx spdx-check
spdx:
	tests/lib/spdx.sh --add
spdx-check:
	tests/lib/spdx.sh --check

# ---- Debian packages -----------------------------------------------------------------------
# make deb: the tracked files as they are in the work tree (HEAD in a clean checkout; untracked
# files are left out) exported to $(BUILD)/deb/scourwatch-VERSION/, .debian/ becoming debian/,
# and dpkg-buildpackage -us -uc -b there; the .deb files land in $(BUILD)/deb/, and lintian
# must report neither an error nor a warning. VERSION is SCOURWATCH_VERSION
# (drivers/drv_version.h; .debian/changelog must agree: test_deb_version). DEB_HOST_ARCH=arm64
# cross-builds (make deb-arm64). make deb-test installs the packages in a fresh Debian 12 root
# (tests/deb/deb-test.sh).
SCOURWATCH_VERSION := $(shell sed -n 's/^\#define SCOURWATCH_VERSION "\(.*\)"/\1/p' drivers/drv_version.h)
DEB_DIR   := $(BUILD)/deb
DEB_SRC   := $(DEB_DIR)/scourwatch-$(SCOURWATCH_VERSION)
DEB_JOBS  ?= 2
.PHONY: deb deb-test
deb:
	rm -rf $(DEB_DIR)
	mkdir -p $(DEB_SRC)
	tree=$$(git stash create); git archive --format=tar "$${tree:-HEAD}" | tar -x -C $(DEB_SRC)
	mv $(DEB_SRC)/.debian $(DEB_SRC)/debian
	cd $(DEB_SRC) && env -u CFLAGS -u CPPFLAGS -u LDFLAGS -u WERROR -u MAKEFLAGS -u MFLAGS \
		DEB_BUILD_OPTIONS="parallel=$(DEB_JOBS) $(DEB_BUILD_OPTIONS)" \
		dpkg-buildpackage -us -uc -b $(DEB_BUILDPACKAGE_OPTS)
	lintian --fail-on error,warning --info --display-level '>=warning' \
		$(DEB_DIR)/scourwatch_$(SCOURWATCH_VERSION)_*.changes
deb-test: deb
	BUILD=$(BUILD) tests/deb/deb-test.sh

# ---- arm64: cross build, run under qemu-user -----------------------------------------------
# make deps-arm64 adds Debian's arm64 architecture (multiarch), the cross toolchain and the
# arm64 -dev packages; make check-arm64 cross-builds scourd, bridge-sim and the unit tests into
# build-arm64/ and runs them under qemu-aarch64-static against the x86-64 build
# (tests/deb/cross-test.sh). Not scour-analyze: libplplot-dev is not co-installable for two
# architectures (installing its arm64 package removes the amd64 one). Separate from make check
# and CI (several minutes under emulation; the README's "arm64" says how long).
ARM64_PACKAGES := crossbuild-essential-arm64 qemu-user-static libfftw3-dev:arm64 \
	liblapacke-dev:arm64 liblapack-dev:arm64 libblas-dev:arm64 libmosquitto-dev:arm64 \
	libsystemd-dev:arm64 libinih-dev:arm64 libjansson-dev:arm64 libcmocka-dev:arm64
ARM64_BUILD := build-arm64
.PHONY: deps-arm64 check-arm64 arm64-build
deps-arm64:
	dpkg --print-foreign-architectures | grep -qx arm64 || dpkg --add-architecture arm64
	apt-get update -q
	DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends $(ARM64_PACKAGES)

arm64-build: $(PROGS:%/scour-analyze=) $(UNIT_BINS)

check-arm64: all
	$(MAKE) BUILD=$(ARM64_BUILD) CC=aarch64-linux-gnu-gcc \
		PKG_CONFIG="PKG_CONFIG_LIBDIR=/usr/lib/aarch64-linux-gnu/pkgconfig:/usr/share/pkgconfig pkg-config" \
		PKG_LIBS="$(filter-out plplot,$(PKG_LIBS))" \
		arm64-build
	BUILD=$(ARM64_BUILD) NATIVE_BUILD=$(BUILD) tests/deb/cross-test.sh
