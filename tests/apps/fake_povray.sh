#!/usr/bin/env bash
# A stand-in for povray (selected with POVSCAN_POVRAY) that misbehaves on one scene, for the fault
# tests. It runs the real povray for everything else.
#   FAKE_POVRAY_MODE   crash (dies of SIGSEGV) | hang (never finishes) | broken (writes a
#                      truncated image) | none
#   FAKE_POVRAY_SCENE  the scene file name (e.g. f000005_cam1.pov) to misbehave on
#   FAKE_POVRAY_TIMES  misbehave this many times, then behave (default: always); the count is kept
#                      in FAKE_POVRAY_STATE (a file)
set -u
REAL=${FAKE_POVRAY_REAL:-povray}
MODE=${FAKE_POVRAY_MODE:-none}
SCENE=${FAKE_POVRAY_SCENE:-}
args=("$@")
driver="" kff=1 out=""
for a in "$@"; do
  case "$a" in
    --version) exec "$REAL" "$@" ;;
    +I*) driver=${a#+I} ;;
    +O*) out=${a#+O} ;;
    +KFF*) kff=${a#+KFF} ;;
  esac
done
# Frame m (1-based) of the animation renders the m-th scene the driver lists.
m=0
if [ "$MODE" != none ] && [ -n "$SCENE" ] && [ -f "$driver" ]; then
  m=$(grep -o '"[^"]*\.pov"' "$driver" | grep -n -F "/$SCENE\"" | head -1 | cut -d: -f1)
  m=${m:-0}
fi
if [ "$m" -gt 0 ] && [ -n "${FAKE_POVRAY_TIMES:-}" ]; then
  count=$(cat "$FAKE_POVRAY_STATE" 2>/dev/null || echo 0)
  if [ "$count" -ge "$FAKE_POVRAY_TIMES" ]; then m=0; else echo $((count + 1)) > "$FAKE_POVRAY_STATE"; fi
fi
[ "$m" -eq 0 ] && exec "$REAL" "$@"
# The frames before m render normally (Subset_End_Frame keeps povray's file names).
if [ "$m" -gt 1 ]; then "$REAL" "${args[@]}" "+EF$((m - 1))" || exit $?; fi
case "$MODE" in
  crash) kill -SEGV $$ ;;
  hang) exec sleep 3600 ;;
  broken)
    # Frame m is written truncated, as by a povray that died mid-write; the rest render normally.
    side=$(mktemp -d)
    others=()
    for a in "${args[@]}"; do case "$a" in +O*) ;; *) others+=("$a") ;; esac; done
    "$REAL" "${others[@]}" "+O$side/x.png" "+SF$m" "+EF$m" || exit $?
    if [ "$kff" -gt 1 ]; then
      name=$(printf "%s%0${#kff}d.png" "${out%.png}" "$m")
    else
      name=$out
    fi
    head -c 60 "$(ls "$side"/x*.png | head -1)" > "$name"
    rm -rf "$side"
    if [ "$m" -lt "$kff" ]; then "$REAL" "${args[@]}" "+SF$((m + 1))" || exit $?; fi
    ;;
esac
