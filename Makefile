# tangle: the two commands of the README do all the set-up.
#   make run    build and run the default case (cases/quick.ini), replacing
#               the run of a previous make run in $(OUT)
#   make test   build, then run the test suite twice: optimised, and under
#               AddressSanitizer + UndefinedBehaviorSanitizer; then the MPI
#               build's test on 1 to 4 ranks
# Also: make validate (long physics runs), make bench (speed), make
# bench-lammps (tangle against LAMMPS), make build-mpi and make bench-mpi
# (on MPI ranks), make fuzz.

BUILD      ?= build
BUILD_SAN  ?= build-san
BUILD_MPI  ?= build-mpi
JOBS       ?= 2
OUT        ?= out/quick
CASE       ?= cases/quick.ini
DEB_PKGS   := cmake gcc make pkg-config libinih-dev libcairo2-dev
MPI_PKGS   := libopenmpi-dev openmpi-bin

.PHONY: all deps mpi-deps fuzz-deps build build-mpi run test test-fast test-san test-mpi validate bench bench-mpi bench-lammps fuzz clean

all: build

# Installs the Debian packages named in $(1) that are missing (as root, or
# through sudo).
define install_missing
	@missing=""; for p in $(1); do \
	  dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q "install ok installed" || missing="$$missing $$p"; \
	done; \
	if [ -n "$$missing" ]; then \
	  echo "installing:$$missing"; \
	  SUDO=""; [ "$$(id -u)" -ne 0 ] && SUDO=sudo; \
	  $$SUDO apt-get update -qq && DEBIAN_FRONTEND=noninteractive $$SUDO apt-get install -y -qq $$missing; \
	fi
endef

deps:
	$(call install_missing,$(DEB_PKGS))

# the MPI build (make build-mpi, make test-mpi) needs Open MPI
mpi-deps: deps
	$(call install_missing,$(MPI_PKGS))

# make fuzz also needs clang and its libFuzzer runtime
fuzz-deps: deps
	$(call install_missing,clang libclang-rt-14-dev)

$(BUILD)/CMakeCache.txt: | deps
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release

build: deps $(BUILD)/CMakeCache.txt
	cmake --build $(BUILD) -j $(JOBS)

# The MPI build, beside the default one (which needs no MPI): mpirun -np N
# $(BUILD_MPI)/tangle ... (docs/architecture.md, "Across processes").
$(BUILD_MPI)/CMakeCache.txt: | mpi-deps
	cmake -S . -B $(BUILD_MPI) -DCMAKE_BUILD_TYPE=Release -DTG_MPI=ON \
	  -DTG_PLAIN_TANGLE=$(CURDIR)/$(BUILD)/tangle

build-mpi: mpi-deps $(BUILD_MPI)/CMakeCache.txt
	cmake --build $(BUILD_MPI) -j $(JOBS) --target test_mpi tangle_bench_mpi tangle_cli

run: build
	./$(BUILD)/tangle run $(CASE) -o $(OUT) --overwrite
	./$(BUILD)/tangle plot $(OUT) -o $(OUT)/plot.png
	./$(BUILD)/tangle render $(OUT) --time $$(awk '$$1=="time_open_s"{print $$2}' $(OUT)/summary.txt) -o $(OUT)/render.png
	@echo "results in $(OUT): summary.txt timeseries.csv clusters.csv snapshots.pvd plot.png render.png"

test-fast: build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

$(BUILD_SAN)/CMakeCache.txt: | deps
	cmake -S . -B $(BUILD_SAN) -DCMAKE_BUILD_TYPE=Debug -DTG_SANITIZE=ON -DCMAKE_C_FLAGS_DEBUG="-O1 -g"

test-san: deps $(BUILD_SAN)/CMakeCache.txt
	cmake --build $(BUILD_SAN) -j $(JOBS)
	cd $(BUILD_SAN) && ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
	  TG_SANITIZED=1 ctest --output-on-failure -j $(JOBS)

# one bed on 1 to 4 ranks and at 2 threads per rank against one process
test-mpi: build build-mpi
	cd $(BUILD_MPI) && ctest --output-on-failure -R test_mpi

test: test-fast test-san test-mpi

validate: build
	sh tests/validate.sh

bench: build
	./$(BUILD)/tangle_bench $(BENCH_ARGS)

# tangle on MPI ranks: the MPI build against the plain one, weak scaling,
# the exchanges' counts, LAMMPS at 2 ranks (docs/performance.md, "On MPI ranks")
bench-mpi: build build-mpi
	$(call install_missing,lammps time)
	BUILD=$(BUILD) BUILD_MPI=$(BUILD_MPI) sh bench/mpi.sh $(ROUNDS)

# tangle against LAMMPS (the Debian package) on the same beds; ROUNDS=3 for
# medians of three (docs/performance.md, "Against LAMMPS")
bench-lammps: build
	$(call install_missing,lammps time)
	BUILD=$(BUILD) sh bench/lammps/run.sh $(ROUNDS)

-include tests/fuzz/fuzz.mk

clean:
	rm -rf $(BUILD) $(BUILD_SAN) $(BUILD_MPI)
