#!/usr/bin/env bash
# The CI-size comparison study: scripts/comparison-study.sh --smoke (two N = 1 scenarios cut to
# 6 s, 1 seed, all four controllers) through `ntrailer compare`, then the generated page checked:
# every section of the template present, every field filled, no NaN, a table per scenario with a
# row (or a refusal) for every controller. Exit 77 (skipped) when the build has no compare.
#   comparison_study_smoke.sh NTRAILER_BINARY SOURCE_DIR
set -euo pipefail
bin="$1"
src="$2"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
set +e
NTRAILER_BIN="$bin" "$src/scripts/comparison-study.sh" --smoke --jobs 1 "$work/out" 2> "$work/err"
rc=$?
set -e
[ "$rc" -eq 77 ] && { cat "$work/err"; exit 77; }
[ "$rc" -eq 0 ] || fail "comparison-study.sh --smoke exited $rc: $(cat "$work/err")"
page="$work/out/comparison.md"
[ -s "$page" ] || fail "no $page"
while IFS= read -r heading; do
  grep -qxF "$heading" "$page" || fail "section '$heading' missing from the page"
done < <(grep '^## ' "$src/scripts/comparison-template.md")
! grep -q '{{' "$page" || fail "an unfilled field: $(grep -m1 '{{' "$page")"
! grep -qiw 'nan' "$page" || fail "a NaN: $(grep -m1 -iw nan "$page")"
for s in n1-parking n1-eight; do
  grep -qF "\`$s\`" "$page" || fail "no table for $s"
done
sed -n '/^## Results$/,/^## Per-step CPU time$/p' "$page" > "$work/results"
sed -n '/^## Per-step CPU time$/,/^## Where VFO wins/p' "$page" > "$work/cpu"
for c in vfo nmpc lqr pure_pursuit; do
  [ "$(grep -cE "^\| $c \|" "$work/results")" -eq 2 ] ||
    fail "controller $c has $(grep -cE "^\| $c \|" "$work/results") result rows, expected one per scenario"
  grep -qE "^\| $c \| [12] \| [0-9.e+]+ \|" "$work/cpu" || fail "no CPU time for $c"
done
grep -qE '^\| mode|smoke study' "$page" || fail "the page does not say it is the smoke study"
echo "ok: $(wc -l < "$page") lines"
