#!/usr/bin/env bash
# Faults during a scan, with nothing lost (issue #19, section 4): Ctrl-C and SIGTERM, a povray that
# crashes, hangs or writes a broken image (tests/apps/fake_povray.sh stands in for it), and a full
# disk (a small tmpfs). Each case checks the message and exit status, that no povray process
# outlives povscan, that the rerun resumes (reuses images) and that its cloud is byte-identical to
# an uninterrupted run's.
# Usage: faults_test.sh POVSCAN SOURCE_DIR
set -uo pipefail
POVSCAN=$1
SRC=$2
CFG=$SRC/tests/apps/data/fault_scan.yaml
FAKE=$SRC/tests/apps/fake_povray.sh
TMP=$(mktemp -d)
MNT=$TMP/mnt
cleanup() {
  mountpoint -q "$MNT" 2>/dev/null && umount "$MNT"
  rm -rf "$TMP"
}
trap cleanup EXIT
fail() { echo "FAIL: $*"; exit 1; }
now() { date +%s.%N; }

# No povray process (nor a stand-in's sleep) may still run on anything under $1.
no_orphans() {
  sleep 0.2
  if pgrep -f -- "$1/" >/dev/null; then
    pgrep -a -f -- "$1/"
    fail "$2: processes outlived povscan"
  fi
}

# The rerun of an interrupted or failed render resumes, and its cloud equals the reference's.
resumes_to_reference() {
  local dir=$1 what=$2
  "$POVSCAN" render "$CFG" -o "$dir" -q >"$TMP/rerun.out" 2>&1 || fail "$what: rerun: $(cat "$TMP/rerun.out")"
  local reused
  reused=$(sed -n 's/.* \([0-9]*\) reused.*/\1/p' "$TMP/rerun.out")
  [ "${reused:-0}" -gt 0 ] || fail "$what: the rerun did not resume: $(cat "$TMP/rerun.out")"
  "$POVSCAN" reconstruct "$dir" --no-truth -q >/dev/null 2>"$TMP/rec.err" || fail "$what: reconstruct: $(cat "$TMP/rec.err")"
  cmp -s "$dir/cloud.ply" "$TMP/ref/cloud.ply" || fail "$what: the resumed cloud differs from the uninterrupted one"
  [ -z "$(find "$dir/images" -name '.tmp-*')" ] || fail "$what: temporary files left in images/"
  echo "ok: $what (the rerun reused $reused images; cloud byte-identical)"
}

"$POVSCAN" scan "$CFG" -o "$TMP/ref" -q --no-truth >/dev/null 2>"$TMP/err" || fail "reference scan: $(cat "$TMP/err")"
total=$(ls "$TMP/ref/images/"*.png | wc -l)

# Ctrl-C (SIGINT) and SIGTERM: stop within a second, no orphans, exit 128 + signal.
set -m  # background jobs in their own process group, SIGINT not ignored (as in a terminal)
for sig in INT TERM; do
  dir=$TMP/sig$sig
  # Two processes of 42 images each: the signal comes mid-batch, with images still to render.
  "$POVSCAN" render "$CFG" -o "$dir" -q -j 2 >/dev/null 2>"$TMP/sig.err" &
  pid=$!
  for _ in $(seq 600); do
    [ "$(ls "$dir/images/"*.png 2>/dev/null | wc -l)" -ge 4 ] && break
    sleep 0.05
  done
  kids=$(pgrep -P $pid | tr '\n' ' ')
  [ -n "$kids" ] || fail "SIG$sig: no povray children to interrupt"
  t0=$(now)
  kill -$sig $pid
  wait $pid
  rc=$?
  t1=$(now)
  want=$((128 + $(kill -l $sig)))
  [ $rc -eq $want ] || fail "SIG$sig: exit status $rc, expected $want: $(cat "$TMP/sig.err")"
  awk -v a="$t0" -v b="$t1" 'BEGIN { exit !(b - a < 1.0) }' || fail "SIG$sig: took $t0 -> $t1"
  grep -q "interrupted by SIG$sig" "$TMP/sig.err" || fail "SIG$sig message: $(cat "$TMP/sig.err")"
  for k in $kids; do kill -0 "$k" 2>/dev/null && fail "SIG$sig: povray $k outlived povscan"; done
  no_orphans "$dir" "SIG$sig"
  done_images=$(ls "$dir/images/"*.png | wc -l)
  [ "$done_images" -lt "$total" ] || fail "SIG$sig: the render finished before the signal"
  resumes_to_reference "$dir" "SIG$sig after $done_images of $total images"
done
set +m

# A povray that crashes, hangs or writes a broken image on one scene, every time: the image is
# retried once, then the render stops naming the scene; the rerun with the real povray resumes.
scene=f000012_cam1.pov
for mode in crash hang broken; do
  dir=$TMP/$mode
  t0=$(now)
  POVSCAN_POVRAY=$FAKE FAKE_POVRAY_MODE=$mode FAKE_POVRAY_SCENE=$scene \
    "$POVSCAN" render "$CFG" -o "$dir" -q >/dev/null 2>"$TMP/$mode.err"
  rc=$?
  t1=$(now)
  [ $rc -eq 2 ] || fail "$mode: exit $rc: $(cat "$TMP/$mode.err")"
  grep -q "scenes/$scene: " "$TMP/$mode.err" || fail "$mode: the message does not name the scene: $(cat "$TMP/$mode.err")"
  grep -q "tried 2 times" "$TMP/$mode.err" || fail "$mode: not retried once: $(cat "$TMP/$mode.err")"
  case $mode in
    crash) grep -q "signal 11" "$TMP/$mode.err" || fail "crash message: $(cat "$TMP/$mode.err")" ;;
    hang) grep -q "wrote no image for 5 s" "$TMP/$mode.err" || fail "hang message: $(cat "$TMP/$mode.err")" ;;
    broken) grep -q "missing or broken" "$TMP/$mode.err" || fail "broken message: $(cat "$TMP/$mode.err")" ;;
  esac
  [ ! -e "$dir/images/${scene%.pov}.png" ] || fail "$mode: the failed image was kept"
  no_orphans "$dir" "$mode"
  echo "ok: $mode stops in $(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.1f", b - a }') s: $(head -1 "$TMP/$mode.err" | cut -c1-150)"
  resumes_to_reference "$dir" "$mode"
done

# Once only: the retry succeeds and the scan completes with the same cloud.
for mode in crash broken; do
  dir=$TMP/once_$mode
  POVSCAN_POVRAY=$FAKE FAKE_POVRAY_MODE=$mode FAKE_POVRAY_SCENE=$scene FAKE_POVRAY_TIMES=1 \
    FAKE_POVRAY_STATE=$TMP/once_$mode.count \
    "$POVSCAN" scan "$CFG" -o "$dir" -q --no-truth >/dev/null 2>"$TMP/once.err" \
    || fail "$mode once: $(cat "$TMP/once.err")"
  [ "$(cat "$TMP/once_$mode.count")" = 1 ] || fail "$mode once: the stand-in did not misbehave"
  cmp -s "$dir/cloud.ply" "$TMP/ref/cloud.ply" || fail "$mode once: the cloud differs"
  echo "ok: one $mode is retried and the cloud is byte-identical"
done

# A full disk: a tmpfs too small for every image. The error names the file; what was written
# stays valid: after the disk grows, the rerun resumes to the same cloud.
mkdir -p "$MNT"
if mount -t tmpfs -o size=900k tmpfs "$MNT" 2>/dev/null; then
  dir=$MNT/scan
  "$POVSCAN" render "$CFG" -o "$dir" -q -j 2 >/dev/null 2>"$TMP/disk.err"  # two processes fill it gradually
  rc=$?
  [ $rc -eq 2 ] || fail "disk full: exit $rc: $(cat "$TMP/disk.err")"
  grep -q "$dir/[^ ]*: .*no space left on the device" "$TMP/disk.err" \
    || fail "disk full: message: $(cat "$TMP/disk.err")"
  no_orphans "$dir" "disk full"
  echo "ok: disk full: $(head -1 "$TMP/disk.err" | cut -c1-160)"
  mount -o remount,size=64m "$MNT" || fail "remount"
  resumes_to_reference "$dir" "disk full"
else
  echo "skip: disk full (cannot mount a tmpfs here)"
fi
echo "faults: all passed"
