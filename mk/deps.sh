#!/usr/bin/env bash
# mk/deps.sh - the Debian 12 packages rtrig builds and tests with.
# As root: installs the missing ones non-interactively. Otherwise: prints the
# exact apt-get line and fails. Each package is listed with what needs it.
set -euo pipefail

pkgs=(
	gcc make pkg-config   # the build
	libcmocka-dev         # unit and integration tests
	libck-dev             # ck_ring: the baseline of make bench-bus
	libinih-dev           # INI configuration files
	libgsl-dev            # polynomial roots, root finding, least squares (rigtune, rigfit)
	gnuplot-nox           # PNG plots (rigtune, rigfit)
	libgpiod-dev          # stepperd: GPIO lines through libgpiod (v1 API)
	liburing-dev          # xbeed and the CAN drivers: I/O through io_uring
	libsystemd-dev        # sd_notify: rtloop's READY=1, STATUS= and watchdog
	rt-tests              # cyclictest: the reference of make bench-latency
	systemd               # systemd-analyze verify of the units (tests/install)
	python3               # JSON checks of --json outputs in the tests
	clang                 # make fuzz: the libFuzzer targets (clang 14 on Debian 12)
	libclang-rt-dev       # ... and libFuzzer's runtime (-fsanitize=fuzzer), which clang
	                      #     only recommends (not installed with --no-install-recommends)
)

missing=()
for p in "${pkgs[@]}"; do
	status=$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null || true)
	[[ "$status" == "install ok installed" ]] || missing+=("$p")
done
[[ ${#missing[@]} -eq 0 ]] && exit 0

line="apt-get install -y --no-install-recommends ${missing[*]}"
if [[ $(id -u) -ne 0 ]]; then
	echo "deps: missing Debian packages: ${missing[*]}" >&2
	echo "deps: run as root:  $line" >&2
	exit 1
fi
echo "deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq --no-install-recommends "${missing[@]}"
