#!/usr/bin/env bash
# Behaviour record/compare for the architecture change (issue: one scenario through clean
# layers). `run.sh record` writes the JSON outputs of simulate, sweep, linearize and solve on
# every bundled problem into tests/behaviour/recorded/; `run.sh compare` runs the same commands
# into a temporary directory and compares every number with tests/behaviour/compare.py.
#
# Each line of commands.txt is: <output name> <launchopt arguments...>; the literal OUT in the
# arguments is replaced by the output path (a file, or a directory for solve).
#
# The records were the pre-refactor program's output. The solve_*.json files were re-recorded
# when the default design basis became the fixed rigid reference (solve_all's variables move
# the rigid launcher) and the slices came to span each variable's whole range (issue 12). All
# files were re-recorded when the simulate summary gained its apogee, impact and free-flight
# maxima (and `range_m` became `range_along_azimuth_m`): `compare` against the previous records
# then found 0 numbers differing in every file, only the new and renamed fields. The nine MRL
# files were re-recorded again when the aft stop came in (a rocket moves only once its thrust
# exceeds its weight along the tube: ~1 µs later for the reconstructed MRL detent, relative
# differences ≤ 2.4e-5; docs/design.md §1.1). sweep_mrl6_interval.json was re-recorded when grid values
# came to be rounded to 13 significant digits (relative differences ≤ 7.9e-11).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
top="$(cd "$here/../.." && pwd)"
mode="${1:-compare}"
cd "$top"
cargo build --release --quiet
bin="$top/target/release/launchopt"
case "$mode" in
  record) dest="$here/recorded"; rm -rf "$dest"; mkdir -p "$dest" ;;
  compare) dest="$(mktemp -d)"; trap 'rm -rf "$dest"' EXIT ;;
  *) echo "usage: run.sh record|compare" >&2; exit 2 ;;
esac
while read -r name args; do
  [[ -z "$name" || "$name" == \#* ]] && continue
  out="$dest/$name"
  # shellcheck disable=SC2086
  "$bin" ${args//OUT/$out} > /dev/null
  # solve writes a directory: keep only solve.json
  if [[ -d "$out" ]]; then mv "$out/solve.json" "$out.json.tmp"; rm -rf "$out"; mv "$out.json.tmp" "$out"; fi
done < "$here/commands.txt"
if [[ "$mode" == compare ]]; then
  python3 "$here/compare.py" "$here/recorded" "$dest"
fi
