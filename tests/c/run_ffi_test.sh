#!/usr/bin/env bash
# Builds librockjoint, compiles tests/c/ffi_test.c against the checked-in header with
# -Wall -Wextra -Werror, runs it under valgrind (no leaks, no invalid accesses) and checks
# that the run it drives has the state hash of the same run from the CLI, and its ROM
# prediction the CLI's.
set -euo pipefail
cd "$(dirname "$0")/../.."
out=target/c-ffi-test
rm -rf "$out" && mkdir -p "$out"

cargo build --release -p rockjoint-ffi -p rockjoint
libs=$(cargo rustc --release -p rockjoint-ffi --lib --crate-type staticlib -- --print native-static-libs 2>&1 \
    | sed -n 's/.*native-static-libs: //p' | tail -1)
cc -std=c11 -Wall -Wextra -Werror -O1 -g -I ffi/include tests/c/ffi_test.c \
    target/release/librockjoint.a $libs -o "$out/ffi_test"

if command -v valgrind >/dev/null; then
    run=(valgrind --quiet --error-exitcode=3 --leak-check=full --show-leak-kinds=definite,indirect --errors-for-leak-kinds=definite,indirect)
else
    echo "valgrind not installed: running without it" >&2
    run=()
fi
target/release/rockjoint fit --runs data/paper_table2.csv --out "$out/rom.json" >/dev/null
"${run[@]}" "$out/ffi_test" "$out/config.toml" "$out/rom.json" | tee "$out/stdout"
from_c=$(sed -n 's/^state_hash //p' "$out/stdout")

target/release/rockjoint shear --config "$out/config.toml" --max-disp-mm 0.2 --threads 1 \
    --no-cache --out "$out/cli" >/dev/null 2>&1
from_cli=$(sed -n 's/.*"state_hash": *"\([0-9a-f]*\)".*/\1/p' "$out/cli/summary.json")
if [ -z "$from_c" ] || [ "$from_c" != "$from_cli" ]; then
    echo "state hash from C ($from_c) differs from the CLI's ($from_cli)" >&2
    exit 1
fi
rom_c=$(sed -n 's/^rom_peak_mpa //p' "$out/stdout")
rom_cli=$(target/release/rockjoint predict --rom "$out/rom.json" --angle 30 --normal-stress 2 \
    --amplitude 0.5 --cycles 100 --json | sed -n 's/.*"peak_mpa":\([^,}]*\).*/\1/p')
if [ -z "$rom_c" ] || ! awk -v a="$rom_c" -v b="$rom_cli" 'BEGIN { exit !(a == b) }'; then
    echo "ROM prediction from C ($rom_c) differs from the CLI's ($rom_cli)" >&2
    exit 1
fi
echo "C ABI test passed (state hash $from_c and ROM peak $rom_c MPa, as the CLI)"
