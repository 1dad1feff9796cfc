#!/usr/bin/env bash
# Builds librockjoint, compiles tests/c/ffi_test.c against the checked-in header with
# -Wall -Wextra -Werror, runs it under valgrind (no leaks, no invalid accesses) and checks
# that the runs it drives have the state hashes of the same runs from the CLI (and of the
# CLI resuming the checkpoint C saved), and its ROM prediction the CLI's.
set -euo pipefail
cd "$(dirname "$0")/../.."
out=target/c-ffi-test
# The Debian packages the test needs (the example links through pkg-config).
need=()
command -v pkg-config >/dev/null || need+=(pkgconf)
command -v valgrind >/dev/null || need+=(valgrind)
if [ ${#need[@]} -gt 0 ]; then
    echo "installing ${need[*]} (Debian packages)" >&2
    if [ "$(id -u)" = 0 ]; then sudo=(); else sudo=(sudo); fi
    "${sudo[@]}" apt-get update -qq >/dev/null
    "${sudo[@]}" apt-get install -y -qq --no-install-recommends "${need[@]}" >/dev/null
fi
rm -rf "$out" && mkdir -p "$out"

# Every target, so the feature set is the one `cargo test --workspace --release` built with
# (dev-dependencies unify features too): nothing of it rebuilt. The native libraries come
# from the library alone (`cargo rustc` takes one package), a build of its own.
cargo build --release --workspace --all-targets
libs=$(cargo rustc --release -p rockjoint-ffi --lib --crate-type staticlib -- --print native-static-libs 2>&1 \
    | sed -n 's/.*native-static-libs: //p' | tail -1)
cc -std=c11 -Wall -Wextra -Werror -O1 -g -I ffi/include tests/c/ffi_test.c \
    target/release/librockjoint.a $libs -o "$out/ffi_test"

run=(valgrind --quiet --error-exitcode=3 --leak-check=full --show-leak-kinds=definite,indirect --errors-for-leak-kinds=definite,indirect)
target/release/rockjoint fit --runs data/paper_table2.csv --out "$out/rom.json" >/dev/null
"${run[@]}" "$out/ffi_test" "$out" "$out/rom.json" | tee "$out/stdout"

# Same bits as the CLI: the direct run, the CLI resuming the checkpoint C saved, the
# cyclic run.
hash_of() { sed -n 's/.*"state_hash": *"\([0-9a-f]*\)".*/\1/p' "$1/summary.json"; }
same() {
    if [ -z "$2" ] || [ "$2" != "$3" ]; then
        echo "$1: state hash from C ($2) differs from the CLI's ($3)" >&2
        exit 1
    fi
}
direct_c=$(sed -n 's/^state_hash //p' "$out/stdout")
target/release/rockjoint shear --config "$out/direct.toml" --threads 1 --no-cache \
    --out "$out/cli" >/dev/null 2>&1
same "direct shear" "$direct_c" "$(hash_of "$out/cli")"
target/release/rockjoint shear --resume "$out/direct.rjck" --threads 1 \
    --out "$out/cli-resumed" >/dev/null 2>&1
same "direct shear resumed by the CLI from C's checkpoint" "$direct_c" "$(hash_of "$out/cli-resumed")"
cyclic_c=$(sed -n 's/^cyclic_state_hash //p' "$out/stdout")
target/release/rockjoint cyclic --config "$out/cyclic.toml" --peak-mpa 2.4 --amplitude 0.5 \
    --cycles 2 --threads 1 --no-cache --out "$out/cli-cyclic" >/dev/null 2>&1
same "cyclic shear" "$cyclic_c" "$(hash_of "$out/cli-cyclic")"

# The fuzz properties (ffi/src/fuzz.rs: random arguments through the C signatures) under
# valgrind, where Miri cannot be installed: an invalid read or write fails. Not the
# constructor property, which builds and steps specimens (4 min under valgrind; the C test
# above covers those paths).
fuzz_bin=$(cargo test --release --workspace --no-run --message-format=json 2>/dev/null \
    | python3 -c 'import sys, json
for line in sys.stdin:
    m = json.loads(line)
    if (m.get("reason") == "compiler-artifact" and m.get("executable")
            and "rockjoint-ffi" in m["package_id"] and m["target"]["name"] == "rockjoint"):
        print(m["executable"])')
valgrind --quiet --error-exitcode=3 "$fuzz_bin" fuzz --skip test_constructors >"$out/fuzz.log" 2>&1 \
    || { cat "$out/fuzz.log" >&2; echo "the fuzz properties failed under valgrind" >&2; exit 1; }

# The example of docs/c-abi.md, built through ffi/install.sh and pkg-config (shared library).
bash ffi/install.sh "$out/prefix" >/dev/null
sed -n '/^```c$/,/^```$/p' docs/c-abi.md | sed '1d;$d' \
    > "$out/example.c"
export PKG_CONFIG_PATH="$out/prefix/lib/pkgconfig"
# shellcheck disable=SC2046 # pkg-config's flags are words
cc -std=c11 -Wall -Wextra -Werror "$out/example.c" $(pkg-config --cflags --libs rockjoint) \
    -o "$out/example"
LD_LIBRARY_PATH="$out/prefix/lib" "$out/example" > "$out/example.out"
if [ "$(grep -c ' mm ' "$out/example.out")" != 5 ]; then
    echo "the example of docs/c-abi.md printed no curve of 5 rows:" >&2
    cat "$out/example.out" >&2
    exit 1
fi

rom_c=$(sed -n 's/^rom_peak_mpa //p' "$out/stdout")
rom_cli=$(target/release/rockjoint predict --rom "$out/rom.json" --angle 30 --normal-stress 2 \
    --amplitude 0.5 --cycles 100 --json | sed -n 's/.*"peak_mpa":\([^,}]*\).*/\1/p')
if [ -z "$rom_c" ] || ! awk -v a="$rom_c" -v b="$rom_cli" 'BEGIN { exit !(a == b) }'; then
    echo "ROM prediction from C ($rom_c) differs from the CLI's ($rom_cli)" >&2
    exit 1
fi
echo "C ABI test passed (state hashes $direct_c and $cyclic_c, ROM peak $rom_c MPa: as the CLI)"
