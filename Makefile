# Two commands on a fresh Debian machine: `make demo` and `make test`. Each installs what it needs.
SHELL := /bin/bash
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
APT_PACKAGES := build-essential python3-dev python3-venv pkg-config \
	libeigen3-dev libfcl-dev libccd-dev libopenni2-dev libgtest-dev libbenchmark-dev \
	libtomlplusplus-dev
# The build requirements are pyproject.toml's (pybind11 pinned there), installed first for the
# editable build without isolation, with make wheel's repair tools (auditwheel, patchelf; pinned to
# the versions tests/python/test_wheel.py was checked with); what the tests need is pyproject's
# `test` extra, which `install` adds.
BUILD_REQUIRES := $(shell sed -n 's/^requires = \[\(.*\)\]/\1/p' pyproject.toml | tr -d ',')
PY_TOOLS := $(BUILD_REQUIRES) cmake ninja "auditwheel==6.8.2" "patchelf==0.19.3.0"
# The recordings others made, read where they are kept and never copied in (kinfilter.datasets):
# ../shared/data beside a checkout, else a folder `kinfilter data --fetch --into` fills by a pinned,
# checksummed download. The tests read them through this variable, and download nothing while it
# is set (tests/python/conftest.py).
SHARED_DATA := $(abspath ../shared/data)
KINFILTER_DATA ?= $(if $(wildcard $(SHARED_DATA)/keraal),$(SHARED_DATA),$(CURDIR)/build/data)
export KINFILTER_DATA
CPP_BUILD := build/cpp
WHEEL_BUILD := build/wheel
ASAN_BUILD := build/asan
JOBS ?= 2

.PHONY: demo test test-cpp test-cpp-sanitized test-python install apt venv data wheel sdist bench stubs clean

demo: install
	$(VENV)/bin/kinfilter demo

test: test-cpp test-cpp-sanitized test-python

# System packages: only what is missing is installed, as root or through sudo.
apt:
	@missing=$$(for p in $(APT_PACKAGES); do dpkg -s $$p >/dev/null 2>&1 || echo $$p; done); \
	if [ -n "$$missing" ]; then \
	  if [ "$$(id -u)" = 0 ]; then SUDO=; \
	  elif command -v sudo >/dev/null; then SUDO=sudo; \
	  else echo "error: missing Debian packages: $$missing; install them as root (apt-get install $$missing)"; exit 1; fi; \
	  echo "installing Debian packages: $$missing"; \
	  $$SUDO apt-get update -qq && DEBIAN_FRONTEND=noninteractive $$SUDO apt-get install -y -qq $$missing; \
	fi

$(VENV)/.tools: Makefile pyproject.toml | apt
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q $(PY_TOOLS)
	touch $@

venv: $(VENV)/.tools

# Every recording the tests read, in $(KINFILTER_DATA): checked against the registry's SHA-256
# where present, downloaded where not.
data: install
	$(VENV)/bin/kinfilter data --fetch --into "$(KINFILTER_DATA)" >/dev/null

# Editable install with a persistent build directory: a no-change rebuild takes seconds.
install: apt venv
	$(PY) -m pip install -q --no-build-isolation -e '.[test]' -Cbuild-dir=build/python

# The wheel to publish, into dist/: built with the venv's tools in a build folder kept between
# runs (a rebuild compiles what changed), then auditwheel copies in the libraries the manylinux
# policy does not promise (FCL, libccd, octomap: kinfilter.libs/), strips them and tags the wheel
# with the oldest manylinux its symbols allow. OpenNI2 is not linked (the core loads it at run
# time), so it is not copied in. The raw and the old repaired wheels are removed first: a wheel
# left from an earlier version is never the one installed.
wheel: apt venv
	rm -rf $(WHEEL_BUILD)/raw dist/kinfilter-*.whl
	$(PY) -m pip wheel -q --no-build-isolation --no-deps -Cbuild-dir=$(WHEEL_BUILD)/cmake -w $(WHEEL_BUILD)/raw .
	PATH=$(CURDIR)/$(VENV)/bin:$$PATH $(VENV)/bin/auditwheel repair --strip -w dist $(WHEEL_BUILD)/raw/kinfilter-*.whl
	@du -h dist/kinfilter-*.whl

# The source distribution, into dist/: the checkout's files less what .gitignore names
# (scikit-build-core's default), by its own build hook (what pip calls), so no other tool is needed.
sdist: venv
	rm -f dist/kinfilter-*.tar.gz
	$(PY) -c 'from scikit_build_core.build import build_sdist; print("dist/" + build_sdist("dist"))'

$(CPP_BUILD)/CMakeCache.txt: | apt venv data
	$(VENV)/bin/cmake -S . -B $(CPP_BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Release \
	  -DKINFILTER_BUILD_TESTS=ON -DKINFILTER_BUILD_BENCHMARKS=ON \
	  -DCMAKE_INSTALL_PREFIX=$(CURDIR)/$(CPP_BUILD)/install \
	  -DCMAKE_MAKE_PROGRAM=$(CURDIR)/$(VENV)/bin/ninja

test-cpp: apt venv $(CPP_BUILD)/CMakeCache.txt
	$(VENV)/bin/cmake --build $(CPP_BUILD) -j $(JOBS)
	$(VENV)/bin/cmake --install $(CPP_BUILD) >/dev/null
	cd $(CPP_BUILD) && ../../$(VENV)/bin/ctest --output-on-failure -j $(JOBS)

# The C++ tests and the fuzz driver again under AddressSanitizer, LeakSanitizer and UBSan, in
# their own build folder (-O1: the sanitizers' checks stay, the build and run stay short). The
# tests run one at a time: the capture tests record from a 30 fps driver in real time, and a
# sanitized reader sharing the cores lags it by frames, which the recorder's frame limit does
# not stop (a limit of 7 recorded 9).
$(ASAN_BUILD)/CMakeCache.txt: | apt venv data
	$(VENV)/bin/cmake -S . -B $(ASAN_BUILD) -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
	  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g" -DKINFILTER_SANITIZE=ON -DKINFILTER_BUILD_TESTS=ON \
	  -DCMAKE_MAKE_PROGRAM=$(CURDIR)/$(VENV)/bin/ninja

test-cpp-sanitized: apt venv $(ASAN_BUILD)/CMakeCache.txt
	$(VENV)/bin/cmake --build $(ASAN_BUILD) -j $(JOBS)
	cd $(ASAN_BUILD) && ASAN_OPTIONS=detect_leaks=1:abort_on_error=0 \
	  LSAN_OPTIONS=suppressions=$(CURDIR)/tests/sanitizers/lsan.supp:print_suppressions=0 \
	  UBSAN_OPTIONS=print_stacktrace=1 ../../$(VENV)/bin/ctest --output-on-failure -j 1

test-python: install data
	$(PY) -m pytest

# kinfilter bench and the Google Benchmark write their JSON; benchmarks/README.md is rendered from it.
bench: install $(CPP_BUILD)/CMakeCache.txt
	$(VENV)/bin/cmake --build $(CPP_BUILD) -j $(JOBS) --target bench_filter bench_multi_filter
	$(VENV)/bin/kinfilter bench --json benchmarks/bench.json
	$(CPP_BUILD)/benchmarks/cpp/bench_filter --benchmark_min_time=0.5 --benchmark_repetitions=5 \
	  --benchmark_report_aggregates_only=true --benchmark_out=benchmarks/bench_filter.json --benchmark_out_format=json
	$(PY) benchmarks/render_readme.py benchmarks/bench.json benchmarks/bench_filter.json > benchmarks/README.md
	$(CPP_BUILD)/benchmarks/cpp/bench_multi_filter --benchmark_min_time=0.5 --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
	$(PY) benchmarks/python/bench_filter_sequence.py
	$(PY) benchmarks/python/bench_filter_file.py
	$(PY) benchmarks/python/bench_multi_filter.py

stubs: install
	$(PY) -m kinfilter._stubs python

clean:
	rm -rf build $(VENV)
