#!/usr/bin/env bash
# Plug-in stripe extractors end to end (issue #12 s.3, docs/plugins.md): the example plug-in
# (examples/plugins/wcog.c) against its built-in twin `cog` in `validate`, `scan`, `dataset` and
# `reconstruct`, column by column to 0.001 px; the scene's `extractor: { plugin: ... }` key; and
# every broken plug-in (tests/image_proc/plugins/bad_plugin.c, a text file) refused with exit 2 and
# one line naming the plug-in (and the image, once one is being extracted), with no cloud written.
# Usage: plugin_test.sh POVSCAN SOURCE_DIR WCOG_SO BAD_PLUGIN_DIR
set -uo pipefail
POVSCAN=$1
SRC=$2
WCOG=$(realpath "$3")
BAD=$(realpath "$4")
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
SCENE=$SRC/tests/pipeline/data/small_step.yaml

# profiles.csv of two folders: the same columns valid, rows within 0.001 px. Prints the worst.
same_profiles() {
  python3 - "$1/profiles.csv" "$2/profiles.csv" <<'EOF' || fail "profiles $1 vs $2"
import csv, math, sys
a = list(csv.DictReader(open(sys.argv[1])))
b = list(csv.DictReader(open(sys.argv[2])))
assert len(a) == len(b) and len(a) > 0, (len(a), len(b))
worst, valid = 0.0, 0
for x, y in zip(a, b):
    key = (x["frame"], x["camera"], x["column"])
    assert key == (y["frame"], y["camera"], y["column"]), key
    assert x["valid"] == y["valid"], ("validity differs", key)
    if x["valid"] == "1":
        valid += 1
        worst = max(worst, abs(float(x["row"]) - float(y["row"])))
assert valid > 100, valid
assert worst < 0.001, worst
print(f"{valid} valid columns, max |row difference| {worst:.3g} px")
EOF
}

# 1. scan with the built-in cog, then the same scan (images reused) with the plug-in.
"$POVSCAN" scan "$SCENE" -o "$TMP/cog" --extractor cog -q >/dev/null 2>"$TMP/err" ||
  fail "scan cog: $(cat "$TMP/err")"
cp -r "$TMP/cog" "$TMP/plug"
rm "$TMP/plug/cloud.ply" "$TMP/plug/profiles.csv"
"$POVSCAN" scan "$SCENE" -o "$TMP/plug" --extractor "plugin:$WCOG" -q >/dev/null 2>"$TMP/err" ||
  fail "scan plugin: $(cat "$TMP/err")"
echo "scan: $(same_profiles "$TMP/cog" "$TMP/plug")"
grep -q '"extractor": "plugin:wcog"' "$TMP/plug/report.json" || fail "report.json extractor"
grep -q "\"extractor_plugin\": \"$WCOG\"" "$TMP/plug/session.json" || fail "session.json plugin"
[ -s "$TMP/plug/cloud.ply" ] || fail "no cloud from the plug-in"

# 2. reconstruct: the session's plug-in is used again without --extractor; --extractor overrides.
rm "$TMP/plug/profiles.csv"
"$POVSCAN" reconstruct "$TMP/plug" -q >/dev/null 2>"$TMP/err" || fail "reconstruct: $(cat "$TMP/err")"
echo "reconstruct: $(same_profiles "$TMP/cog" "$TMP/plug")"
grep -q '"extractor": "plugin:wcog"' "$TMP/plug/report.json" || fail "reconstruct kept the plug-in"

# 3. The scene's extractor block names the plug-in (relative to the scene file).
mkdir -p "$TMP/scene/plugins"
cp "$WCOG" "$TMP/scene/plugins/"
sed "s|^probe: small_probe.yaml|probe: $SRC/tests/pipeline/data/small_probe.yaml|" "$SCENE" \
  >"$TMP/scene/scene.yaml"
echo "extractor: { plugin: plugins/$(basename "$WCOG") }" >>"$TMP/scene/scene.yaml"
cp -r "$TMP/cog" "$TMP/yaml"
rm -rf "$TMP/yaml/profiles.csv" "$TMP/yaml/session.json"
"$POVSCAN" scan "$TMP/scene/scene.yaml" -o "$TMP/yaml" -q >/dev/null 2>"$TMP/err" ||
  fail "scan with extractor.plugin: $(cat "$TMP/err")"
echo "extractor.plugin: $(same_profiles "$TMP/cog" "$TMP/yaml")"

# 3b. dataset: the plug-in's profiles become the dataset's extractor_profiles.csv, named in
# dataset.yaml; the same rows as a dataset made with cog, to 0.001 px.
"$POVSCAN" dataset "$SCENE" -o "$TMP/ds_cog" --extractor cog -q >/dev/null 2>"$TMP/err" ||
  fail "dataset cog: $(cat "$TMP/err")"
"$POVSCAN" dataset "$SCENE" -o "$TMP/ds_plug" --extractor "plugin:$WCOG" -q >/dev/null \
  2>"$TMP/err" || fail "dataset plugin: $(cat "$TMP/err")"
grep -q "^ *extractor: plugin:wcog$" "$TMP/ds_plug/dataset.yaml" ||
  fail "dataset.yaml does not name the plug-in: $(grep extractor "$TMP/ds_plug/dataset.yaml")"
python3 - "$TMP/ds_cog/extractor_profiles.csv" "$TMP/ds_plug/extractor_profiles.csv" <<'PY' ||
import csv, sys
a = list(csv.DictReader(open(sys.argv[1])))
b = list(csv.DictReader(open(sys.argv[2])))
assert len(a) == len(b) and len(a) > 0, (len(a), len(b))
valid = sum(x["valid"] == "1" for x in a)
assert valid > 100, valid
for x, y in zip(a, b):
    assert (x["image"], x["column"], x["valid"]) == (y["image"], y["column"], y["valid"]), (x, y)
    if x["valid"] == "1":
        assert abs(float(x["row"]) - float(y["row"])) < 0.001, (x, y)
print(f"dataset: {valid} valid columns of plugin:wcog within 0.001 px of cog")
PY
  fail "dataset profiles"

# 4. validate: the plug-in beside the built-in twin, the same figures in validation.csv.
cat >"$TMP/validate.yaml" <<EOF
validate:
  probe: $SRC/examples/probes/paper_probe.yaml
  target: { kind: plane, depth_mm: 150 }
  sweeps: { noise: [none, industrial_cmos], skew_deg: [0, 10] }
  extractors: [cog, gaussian]
  columns: [200, 279]
  repeats: 1
EOF
"$POVSCAN" validate --extractor "plugin:$WCOG" "$TMP/validate.yaml" -o "$TMP/val" -q \
  >/dev/null 2>"$TMP/err" || fail "validate: $(cat "$TMP/err")"
python3 - "$TMP/val/validation.csv" <<'EOF' || fail "validation.csv"
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
cond = lambda r: tuple(r[k] for k in ("noise", "stripe_sigma_mm", "slope_deg", "albedo", "skew_deg", "average_px"))
cog = {cond(r): r for r in rows if r["extractor"] == "cog"}
plug = {cond(r): r for r in rows if r["extractor"] == "plugin:wcog"}
assert len(cog) == 3 and cog.keys() == plug.keys(), (cog.keys(), plug.keys())
worst = 0.0
for c in cog:
    assert cog[c]["samples"] == plug[c]["samples"] and int(cog[c]["samples"]) > 0, c
    for k in ("bias_px", "rms_px", "p99_px"):
        worst = max(worst, abs(float(cog[c][k]) - float(plug[c][k])))
    for k in ("false_rate", "dropout_rate"):
        assert cog[c][k] == plug[c][k], (c, k)
assert worst < 0.001, worst
print(f"validate: 3 conditions, bias/rms/p99 of plugin:wcog within {worst:.3g} px of cog")
EOF
[ -s "$TMP/val/error_vs_noise.png" ] || fail "no plot"

# 5. Broken plug-ins: exit 2, one line, the plug-in named (and the image where one was given).
printf 'not an ELF file\n' >"$TMP/not_a_library.so"
broken() {  # LABEL PLUGIN EXPECTED [IMAGE]
  local label=$1 lib=$2 expected=$3 image=${4:-}
  rm -rf "$TMP/b"
  cp -r "$TMP/cog" "$TMP/b"
  rm "$TMP/b/cloud.ply"
  "$POVSCAN" reconstruct "$TMP/b" --extractor "plugin:$lib" -q >/dev/null 2>"$TMP/err"
  local rc=$?
  printf '  %-14s exit %d: %s\n' "$label" $rc "$(head -c 300 "$TMP/err")"
  [ $rc -eq 2 ] || fail "$label: exit $rc: $(cat "$TMP/err")"
  [ "$(wc -l <"$TMP/err")" -eq 1 ] || fail "$label: more than one line: $(cat "$TMP/err")"
  grep -qF "plug-in $lib: " "$TMP/err" || fail "$label: the plug-in is not named"
  grep -qF "$expected" "$TMP/err" || fail "$label: expected '$expected'"
  [ -z "$image" ] || grep -qE "on image $TMP/b/images/[^ ]+\.png" "$TMP/err" ||
    fail "$label: the image is not named"
  [ ! -e "$TMP/b/cloud.ply" ] || fail "$label: a cloud was written"
}
echo "broken plug-ins:"
broken not_a_library "$TMP/not_a_library.so" "cannot load the library"
broken wrong_abi "$BAD/bad_wrong_abi.so" "built for extractor ABI version 999"
broken no_entry "$BAD/bad_no_entry.so" "exports no povscan_extractor_entry"
broken nan "$BAD/bad_nan.so" "returned row nan at column 3 (not finite)" image
broken out_of_range "$BAD/bad_out_of_range.so" "outside the band of rows" image
broken crash "$BAD/bad_crash.so" "crashed (signal 11, Segmentation fault)" image
broken fail "$BAD/bad_fail.so" "failed (extract returned 7)" image
"$POVSCAN" validate "$TMP/validate.yaml" -o "$TMP/val" -q --extractor "plugin:$BAD/bad_crash.so" \
  >/dev/null 2>"$TMP/err"
rc=$?
[ $rc -eq 2 ] || fail "validate with a crashing plug-in: exit $rc"
grep -qE "plug-in $BAD/bad_crash.so: crashed \(signal 11, Segmentation fault\) on image .*frame.png \(noise none, repeat 0\)" \
  "$TMP/err" || fail "validate crash message: $(cat "$TMP/err")"
"$POVSCAN" validate "$TMP/validate.yaml" -o "$TMP/val2" -q --extractor "plugin:$WCOG" \
  --extractor "plugin:$TMP/scene/plugins/$(basename "$WCOG")" 2>"$TMP/err" >/dev/null
rc=$?
[ $rc -eq 2 ] && grep -qF "extractor 'plugin:wcog' is listed twice" "$TMP/err" ||
  fail "two plug-ins of one name: exit $rc: $(cat "$TMP/err")"
"$POVSCAN" scan "$SCENE" -o "$TMP/x" --extractor "plugin:$TMP/none.so" 2>"$TMP/err"
rc=$?
[ $rc -eq 2 ] && grep -qF -- "--extractor: plug-in $TMP/none.so: no such file" "$TMP/err" ||
  fail "missing plug-in: exit $rc: $(cat "$TMP/err")"
[ ! -e "$TMP/x/images" ] || fail "a missing plug-in still rendered"
echo "plugin_test: all passed"
