#!/usr/bin/env bash
# The live view's flags and `povscan view` end to end: bad values exit 2 with one line, the page
# and the state are served on 127.0.0.1, SIGTERM ends the lingering server cleanly (exit 0).
# Usage: live_cli_test.sh POVSCAN SOURCE_DIR
set -uo pipefail
POVSCAN=$1
SRC=$2
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"; kill $(jobs -p) 2>/dev/null' EXIT
fail() { echo "FAIL: $*"; exit 1; }
CFG="$SRC/tests/pipeline/data/small_step.yaml"

"$POVSCAN" scan "$CFG" -o "$TMP/o" --live-address 0.0.0.0 2>"$TMP/err"; rc=$?
[ $rc -eq 2 ] || fail "--live-address without --live: exit $rc"
grep -q -- "--live-address: needs --live" "$TMP/err" || fail "message: $(cat "$TMP/err")"
"$POVSCAN" scan "$CFG" -o "$TMP/o" --live 99999 2>"$TMP/err"; rc=$?
[ $rc -eq 2 ] || fail "bad port: exit $rc"
grep -q -- "--live: expected a port 0-65535" "$TMP/err" || fail "message: $(cat "$TMP/err")"
"$POVSCAN" view "$TMP" 2>"$TMP/err"; rc=$?
[ $rc -eq 2 ] || fail "view of no scan: exit $rc"
grep -q "not a scan folder" "$TMP/err" || fail "message: $(cat "$TMP/err")"

# A live scan on any free port that lingers 30 s; the state is served, SIGTERM ends it with 0.
"$POVSCAN" scan "$CFG" -o "$TMP/live" --live 0 --live-linger 30 -q >"$TMP/out" 2>"$TMP/err" &
pid=$!
for _ in $(seq 300); do grep -q "stays at" "$TMP/err" && break; sleep 0.1; done
url=$(sed -n 's/^live view: \(http:[^ ]*\)$/\1/p' "$TMP/err" | head -1)
case "$url" in http://127.0.0.1:*/) ;; *) fail "no 127.0.0.1 address printed: $(cat "$TMP/err")";; esac
grep -q "wrote .*report.json" "$TMP/out" || fail "brief report not printed before lingering"
/usr/bin/python3 - "$url" "$TMP/live/report.json" <<'PY' || fail "state"
import json, sys, urllib.request
url, report = sys.argv[1], json.load(open(sys.argv[2]))
state = json.load(urllib.request.urlopen(url + "api/state"))
assert state["status"] == "done", state["status"]
assert state["points"] == report["points"], (state["points"], report["points"])
page = urllib.request.urlopen(url).read().decode()
assert "viewer.js" in page and "three.min.js" in page
PY
# A second server on the same port is refused, not shared.
port=${url##*:}; port=${port%/}
"$POVSCAN" view "$TMP/live" --port "$port" --linger 0 2>"$TMP/err2"; rc=$?
[ $rc -eq 2 ] || fail "second server on port $port: exit $rc"
grep -q "cannot listen" "$TMP/err2" || fail "busy port message: $(cat "$TMP/err2")"
kill -TERM $pid
wait $pid; rc=$?
[ $rc -eq 0 ] || fail "SIGTERM while lingering: exit $rc"
echo "live CLI tests passed"
