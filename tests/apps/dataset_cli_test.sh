#!/usr/bin/env bash
# povscan dataset and povscan score end to end (issue #12): a tiny dataset through the real
# povray binary, its built-in extractor's profiles and its cloud scored, then every bad input
# refused with exit 2 and ONE line on stderr naming the file and line (or the flag), with no
# score.json or score.md written; a configuration too large is refused before anything renders.
# Usage: dataset_cli_test.sh POVSCAN SOURCE_DIR
set -uo pipefail
POVSCAN=$1
SRC=$2
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
FAILED=0
fail() { echo "FAIL: $*"; FAILED=1; }
CONFIG=$SRC/tests/pipeline/data/small_step.yaml
D=$TMP/ds

if ! "$POVSCAN" dataset "$CONFIG" -o "$D" -q >"$TMP/out" 2>"$TMP/err"; then
  echo "FAIL: povscan dataset: $(cat "$TMP/err")"
  exit 1
fi
cat "$TMP/out"
for f in dataset.yaml images.csv poses.csv calibration.yaml truth.csv crossings.csv \
  extractor_profiles.csv cloud.ply report.json; do
  [ -s "$D/$f" ] || fail "the dataset has no $f"
done
"$POVSCAN" score "$D" --profiles "$D/extractor_profiles.csv" -o "$TMP/s1" >"$TMP/out" 2>"$TMP/err" ||
  fail "score --profiles: $(cat "$TMP/err")"
[ -s "$TMP/s1/score.json" ] && [ -s "$TMP/s1/score.md" ] || fail "score --profiles wrote no score"
"$POVSCAN" score "$D" --cloud "$D/cloud.ply" -o "$TMP/s2" >"$TMP/out" 2>"$TMP/err" ||
  fail "score --cloud: $(cat "$TMP/err")"
grep -q '"coverage"' "$TMP/s2/score.json" || fail "score --cloud wrote no coverage"

# refused LABEL TEXT COMMAND...: exit 2, one line on stderr containing TEXT, no score in $TMP/bad.
refused() {
  local label=$1 text=$2
  shift 2
  rm -rf "$TMP/bad"
  "$@" >"$TMP/out" 2>"$TMP/err"
  local rc=$?
  printf '%-28s %s\n' "$label" "$(head -c 300 "$TMP/err")"
  [ $rc -eq 2 ] || fail "$label: exit $rc (expected 2): $(head -c 400 "$TMP/err")"
  [ "$(wc -l <"$TMP/err")" -eq 1 ] || fail "$label: $(wc -l <"$TMP/err") lines on stderr"
  grep -qF -- "$text" "$TMP/err" || fail "$label: stderr does not say '$text'"
  [ ! -e "$TMP/bad/score.json" ] && [ ! -e "$TMP/bad/score.md" ] || fail "$label: a score was written"
}
profiles() { printf 'image,column,row,valid\n%b' "$1" >"$TMP/bad.csv"; echo "$TMP/bad.csv"; }
score() { echo "$POVSCAN" score "$D" -o "$TMP/bad" --profiles; }

refused "malformed row" "bad.csv:3: malformed row" $(score) "$(profiles '0,1,60,1\n0,2\n')"
refused "unknown image" "bad.csv:2: unknown image 999" $(score) "$(profiles '999,1,60,1\n')"
refused "column out of range" "bad.csv:2: column 96 out of range" $(score) "$(profiles '0,96,60,1\n')"
refused "NaN row" "bad.csv:2: row 'nan' is not a finite number" $(score) "$(profiles '0,1,nan,1\n')"
refused "row outside the image" "bad.csv:2: row 500 is outside image 0" $(score) "$(profiles '0,1,500,1\n')"
refused "column twice" "bad.csv:3: image 0 column 1 reported twice" $(score) "$(profiles '0,1,60,1\n0,1,61,1\n')"
refused "bad header" "bad.csv:1: unknown column 'depth'" \
  "$POVSCAN" score "$D" -o "$TMP/bad" --profiles "$(printf 'image,column,depth\n' >"$TMP/bad.csv"; echo "$TMP/bad.csv")"
refused "no profiles file" "nothing.csv: cannot read" "$POVSCAN" score "$D" -o "$TMP/bad" --profiles "$TMP/nothing.csv"
refused "not a dataset" "no such dataset folder" "$POVSCAN" score "$TMP/none" -o "$TMP/bad" --profiles "$TMP/bad.csv"
refused "neither input" "--profiles" "$POVSCAN" score "$D" -o "$TMP/bad"
mkdir "$TMP/part" && cp "$D"/{dataset.yaml,images.csv,calibration.yaml} "$TMP/part/"
refused "incomplete dataset" "crossings.csv: cannot read the truth" \
  "$POVSCAN" score "$TMP/part" -o "$TMP/bad" --profiles "$D/extractor_profiles.csv"
printf 'solid x\n' >"$TMP/bad.ply"
refused "not a PLY" "bad.ply:1: not a PLY file" "$POVSCAN" score "$D" -o "$TMP/bad" --cloud "$TMP/bad.ply"
printf 'ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\nend_header\n1 2 3\n' >"$TMP/short.ply"
refused "truncated PLY" "short.ply: truncated" "$POVSCAN" score "$D" -o "$TMP/bad" --cloud "$TMP/short.ply"

# A dataset's configuration is bounded as scan's is: refused before anything is written.
sed -e "s|probe: small_probe.yaml|probe: $SRC/tests/pipeline/data/small_probe.yaml|" \
  -e 's|speed: 50|speed: 1e-9|' "$CONFIG" >"$TMP/huge.yaml"
refused "huge dataset" "key 'scan.speed'" "$POVSCAN" dataset "$TMP/huge.yaml" -o "$TMP/huge" -q
[ ! -e "$TMP/huge" ] || fail "the refused dataset left $TMP/huge"
refused "dataset --no-truth" "--no-truth" "$POVSCAN" dataset "$CONFIG" -o "$TMP/nt" -q --no-truth
[ ! -e "$TMP/nt" ] || fail "the refused dataset left $TMP/nt"

[ $FAILED -eq 0 ] && echo "dataset CLI: all checks passed"
exit $FAILED
