#!/usr/bin/env bash
# Runs the reference run on a Cortex-M4F under qemu (mps2-an386) and checks its state hash
# against the x86_64 golden value of tests/tests/reference_run.rs (which the test suite
# checks on the host): the same bits on both targets.
set -euo pipefail
cd "$(dirname "$0")"
if ! command -v qemu-system-arm >/dev/null; then
    echo "installing qemu-system-arm (Debian package)" >&2
    if [ "$(id -u)" = 0 ]; then sudo=(); else sudo=(sudo); fi
    "${sudo[@]}" apt-get update -qq >/dev/null
    "${sudo[@]}" apt-get install -y -qq --no-install-recommends qemu-system-arm >/dev/null
fi
out=$(timeout 600 cargo run --release 2>/dev/null)
echo "$out"
on_arm=$(sed -n 's/^reference state_hash //p' <<<"$out")
golden=$(sed -n 's/^const GOLDEN: u64 = 0x\([0-9a-f_]*\);/\1/p' ../../tests/tests/reference_run.rs | tr -d _)
if [ -z "$on_arm" ] || [ "$on_arm" != "$golden" ]; then
    echo "Cortex-M4F state hash '$on_arm' differs from the x86_64 golden '$golden'" >&2
    exit 1
fi
echo "Cortex-M4F (qemu mps2-an386): state hash $on_arm, as on x86_64"
