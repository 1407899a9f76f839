#!/usr/bin/env bash
# povscan benchmark end to end (issue #12 s.5, docs/benchmark.md) through the real povray binary:
# a tiny suite (a small planar sweep and a small noisy scan dataset) with every built-in extractor
# and the example plug-in. Checks that the plug-in's rows agree with its built-in twin `cog` to
# 0.001 px; that the scan's own extractor, re-run on the dataset's image files, reproduces
# `povscan score` of the scan's profiles to 1e-6; that each dataset's listing (dataset.sha256)
# holds for its files, checked with Python's hashlib and OpenCV, and hashes to the leaderboard's
# sha256; that a second run from nothing gives the same hashes; and that bad input exits 2 with
# one line and writes no leaderboard.
# Usage: benchmark_test.sh POVSCAN SOURCE_DIR WCOG_SO BAD_PLUGIN_DIR
set -uo pipefail
POVSCAN=$1
SRC=$2
WCOG=$(realpath "$3")
BAD=$(realpath "$4")
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
DATA=$SRC/tests/pipeline/data
cat >"$TMP/suite.yaml" <<YAML
benchmark:
  planar: { name: flat, config: $DATA/validate_small.yaml }
  scans:
    - { name: edges, config: $DATA/small_step_noisy.yaml, max_frames: 4 }
YAML

"$POVSCAN" benchmark "$TMP/suite.yaml" -o "$TMP/b1" --extractor "plugin:$WCOG" -q >"$TMP/out" \
  2>"$TMP/err" || fail "benchmark: $(cat "$TMP/err")"
cat "$TMP/out"
for f in leaderboard.md leaderboard.csv leaderboard.json flat/dataset.sha256 edges/dataset.sha256; do
  [ -s "$TMP/b1/$f" ] || fail "no $f"
done

# The plug-in against cog, and the scene's extractor against povscan score of its own profiles.
"$POVSCAN" score "$TMP/b1/edges" --profiles "$TMP/b1/edges/extractor_profiles.csv" \
  -o "$TMP/score" >/dev/null 2>"$TMP/err" || fail "score: $(cat "$TMP/err")"
python3 - "$TMP/b1/leaderboard.csv" "$TMP/score/score.json" "$TMP/b1/edges/dataset.yaml" <<'PY' ||
import csv, json, sys
rows = list(csv.DictReader(open(sys.argv[1])))
by = {(r["entry"], r["extractor"]): r for r in rows}
names = {r["extractor"] for r in rows}
assert names == {"peak", "cog", "parabola", "gaussian", "blais_rioux", "steger", "ogorman",
                 "plugin:wcog"}, names
for entry in ("flat", "edges"):
    ranks = sorted(int(r["rank"]) for r in rows if r["entry"] == entry)
    assert ranks == list(range(1, 9)), (entry, ranks)
    c, p = by[(entry, "cog")], by[(entry, "plugin:wcog")]
    assert int(c["samples"]) > 100 and c["samples"] == p["samples"], (entry, c, p)
    for k in ("bias_px", "rms_px", "p99_px"):
        assert abs(float(c[k]) - float(p[k])) < 0.001, (entry, k, c[k], p[k])
    for k in ("false_rate", "dropout_rate"):
        assert abs(float(c[k]) - float(p[k])) < 1e-9, (entry, k, c[k], p[k])
    print(f"{entry}: plugin:wcog rms {p['rms_px']} px, cog {c['rms_px']} px")
scene_extractor = [l.split(":", 1)[1].strip() for l in open(sys.argv[3]) if
                   l.strip().startswith("extractor:")][0]
own, s = by[("edges", scene_extractor)], json.load(open(sys.argv[2]))["all"]
assert int(own["samples"]) == s["samples"], (own, s)
for k in ("bias_px", "rms_px", "p99_px", "false_rate", "dropout_rate", "rms_mm"):
    assert abs(float(own[k]) - s[k]) <= 1e-6, (k, own[k], s[k])
print(f"edges: {scene_extractor} from the dataset's files = score of the scan's profiles")
PY
  fail "leaderboard figures"

# The hashes, checked from outside povscan: each listed text file by its bytes (hashlib), each
# image by its pixels as numpy holds them after cv2.imread; the listing hashes to the
# leaderboard's sha256.
hashes() {
  for e in flat edges; do
    /usr/bin/python3 - "$1/$e" <<'PY' || fail "dataset.sha256 of $1/$e"
import cv2, hashlib, os, sys
d = sys.argv[1]
lines = open(os.path.join(d, "dataset.sha256")).read().splitlines()
assert len(lines) >= 3, lines
for line in lines:
    h, path = line.split("  ", 1)
    f = os.path.join(d, path)
    if path.endswith((".png", ".tif")):
        got = hashlib.sha256(cv2.imread(f, cv2.IMREAD_UNCHANGED).tobytes()).hexdigest()
    else:
        got = hashlib.sha256(open(f, "rb").read()).hexdigest()
    assert got == h, (path, got, h)
PY
    h=$(sha256sum "$1/$e/dataset.sha256" | cut -d' ' -f1)
    grep -q "^$e,$h," "$1/leaderboard.csv" || fail "$e's sha256 $h is not the leaderboard's"
    echo "$e $h"
  done
}
hashes "$TMP/b1" >"$TMP/h1" || exit 1
grep -q '"sha256"' "$TMP/b1/leaderboard.json" || fail "leaderboard.json has no sha256"
"$POVSCAN" benchmark "$TMP/suite.yaml" -o "$TMP/b2" -q >/dev/null 2>"$TMP/err" ||
  fail "second benchmark: $(cat "$TMP/err")"
hashes "$TMP/b2" >"$TMP/h2" || exit 1
cmp -s "$TMP/h1" "$TMP/h2" || fail "two runs gave different datasets: $(cat "$TMP/h1" "$TMP/h2")"
echo "hashes: $(tr '\n' ' ' <"$TMP/h1")"

# Bad input: exit 2, one line, no leaderboard.
refuse() {
  local expect=$1
  shift
  rm -rf "$TMP/bad"
  "$POVSCAN" benchmark "$@" -o "$TMP/bad" -q >/dev/null 2>"$TMP/err"
  local rc=$?
  [ $rc -eq 2 ] || fail "exit $rc, not 2, for: $* ($(cat "$TMP/err"))"
  [ "$(wc -l <"$TMP/err")" -eq 1 ] || fail "not one line for $*: $(cat "$TMP/err")"
  grep -q -- "$expect" "$TMP/err" || fail "'$expect' not in: $(cat "$TMP/err")"
  [ ! -e "$TMP/bad/leaderboard.csv" ] || fail "a leaderboard was written for $*"
}
printf 'benchmark:\n  scans: [{ name: e, config: %s, frames: 2 }]\n' "$DATA/small_step.yaml" \
  >"$TMP/unknown.yaml"
refuse "unknown.yaml:2" "$TMP/unknown.yaml"
refuse "no such file" "$TMP/missing.yaml"
refuse "already in the suite" "$TMP/suite.yaml" --extractor cog
refuse "plug-in" "$TMP/suite.yaml" --extractor "plugin:$TMP/nothing.so"
refuse "bad_crash" "$TMP/suite.yaml" --extractor "plugin:$BAD/bad_crash.so"
printf 'benchmark:\n  scans: [{ name: e, config: %s }]\n' "$SRC/examples/step_block.yaml" \
  >"$TMP/big.yaml"
refuse "limit" "$TMP/big.yaml" --limit frames=10
echo "bad input: 6 cases refused"
