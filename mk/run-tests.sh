#!/usr/bin/env bash
# mk/run-tests.sh - runs test programs one after another, each under a
# generous timeout, and prints one verdict line per program and a summary.
# Exit status: 0 when every program passed, 1 otherwise.
set -u
timeout_s=${TEST_TIMEOUT_S:-600}
failed=()
for t in "$@"; do
	if [[ ! -x "$t" ]]; then
		echo "run-tests: $t: no such test program (see 'make all')" >&2
		failed+=("$(basename "$t")")
		continue
	fi
	echo "=== $(basename "$t")"
	start=$(date +%s%N)
	timeout --kill-after=10 "$timeout_s" "$t"
	rc=$?
	ms=$((($(date +%s%N) - start) / 1000000))
	secs="$((ms / 1000)).$(((ms % 1000) / 100))"
	if [[ $rc -eq 0 ]]; then
		echo "--- PASS $(basename "$t") (${secs} s)"
	else
		[[ $rc -eq 124 ]] && echo "--- TIMEOUT after ${timeout_s} s" >&2
		echo "--- FAIL $(basename "$t") (status $rc, ${secs} s)"
		failed+=("$(basename "$t")")
	fi
done
echo
if [[ ${#failed[@]} -eq 0 ]]; then
	echo "all $# test programs passed"
	exit 0
fi
echo "${#failed[@]} of $# test programs failed: ${failed[*]}"
exit 1
