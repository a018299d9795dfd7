#!/usr/bin/env bash
# palpad --replay of fingertips on a tty (docs/capture.md): records one short run (contact and two
# squeeze steps) with both fingertips on palpa-sim's pseudo-terminals — palpad's capture holds
# them as serial records (LINKTYPE_USER0) —, then replays the capture with --replay and expects
# exit 0 and the recorded outcome, whatever it was (finished, or aborted on the loaded machine).
#   serial_fingers_replay.sh PALPA_SIM PALPAD PALPACTL
set -euo pipefail
sim_bin="$1" palpad_bin="$2" palpactl_bin="$3"
cd "$(dirname "$0")/../.."

dir=$(mktemp -d "${TMPDIR:-/tmp}/palpa-serial.XXXXXX")
sim_pid="" palpad_pid=""
cleanup() {
  [ -n "$palpad_pid" ] && { kill -TERM "$palpad_pid" 2>/dev/null || true; wait "$palpad_pid" 2>/dev/null || true; }
  [ -n "$sim_pid" ] && { kill -TERM "$sim_pid" 2>/dev/null || true; wait "$sim_pid" 2>/dev/null || true; }
  rm -rf "$dir"
}
trap cleanup EXIT
fail() {
  echo "serial_fingers_replay: $*" >&2
  for f in sim.log palpad.log explore.err replay.err; do
    [ -f "$dir/$f" ] && { echo "--- $f" >&2; tail -20 "$dir/$f" >&2; }
  done
  exit 1
}

python3 - config/sim.yaml "$dir/start.yaml" <<'EOF'
import os, sys, yaml
src, dst = sys.argv[1], sys.argv[2]
c = yaml.safe_load(open(src))
base = os.path.dirname(os.path.abspath(src))
for f in c["fingers"]:
    f["calibration"]["file"] = os.path.join(base, f["calibration"]["file"])
c["fri"]["send_period_ms"] = 10
c["explorer"].update({"phases": ["contact", "squeeze"], "approach_speed": 0.01, "squeeze_steps": 2, "step_hold": 0.15})
yaml.safe_dump(c, open(dst, "w"), sort_keys=False)
EOF
"$sim_bin" --catalog config/catalog.yaml --object denkmit_m --seed 7 --speed 2 --runtime-dir "$dir" \
  --config "$dir/start.yaml" >"$dir/sim.log" 2>&1 &
sim_pid=$!
for _ in $(seq 200); do [ -f "$dir/endpoints.json" ] && break; sleep 0.1; done
[ -f "$dir/endpoints.json" ] || fail "palpa-sim wrote no endpoints.json"
# Both fingertips on their pseudo-terminals instead of TCP.
python3 - "$dir/palpad.yaml" "$dir/endpoints.json" <<'EOF'
import json, sys, yaml
c = yaml.safe_load(open(sys.argv[1]))
e = json.load(open(sys.argv[2]))
for f, ef in zip(c["fingers"], e["fingers"]):
    f["transport"] = "serial"
    f["device"] = ef["pty"]
    f.pop("host", None)
    f.pop("port", None)
yaml.safe_dump(c, open(sys.argv[1], "w"), sort_keys=False)
EOF
"$palpad_bin" --config "$dir/palpad.yaml" >"$dir/palpad.log" 2>&1 &
palpad_pid=$!
up=0
for _ in $(seq 150); do
  if "$palpactl_bin" --socket "$dir/palpad.sock" status --json 2>/dev/null |
     python3 -c 'import json,sys; d=json.load(sys.stdin)["devices"]; sys.exit(0 if d["gripper"].get("homed") and all(d[f]["state"]=="ok" and d[f]["transport"]=="serial" for f in ("finger1","finger2")) else 1)' 2>/dev/null; then
    up=1
    break
  fi
  sleep 0.2
done
((up)) || fail "the cell with serial fingertips did not come up"
"$palpactl_bin" --socket "$dir/palpad.sock" explore --label denkmit_m --json >"$dir/result.json" 2>"$dir/explore.err" || true
capture=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["capture"] or "")' "$dir/result.json" 2>/dev/null) ||
  fail "explore gave no result: $(cat "$dir/result.json")"
[ -f "$capture" ] || fail "the run has no capture: $(cat "$dir/result.json")"
kill -TERM "$palpad_pid"; wait "$palpad_pid" || true; palpad_pid=""
kill -TERM "$sim_pid"; wait "$sim_pid" || true; sim_pid=""
# The fingertips' bytes are serial records (interface 1), not TCP.
python3 - "$capture" <<'EOF' || fail "the capture holds no serial records of both fingertips"
import struct, sys
b = open(sys.argv[1], "rb").read()
seen, off = set(), 0
while off + 12 <= len(b):
    kind, length = struct.unpack_from("<II", b, off)
    if kind == 6 and struct.unpack_from("<I", b, off + 8)[0] == 1 and b[off + 28] == 1:
        seen.add(b[off + 29])
    off += length
sys.exit(0 if {2, 3} <= seen else 1)
EOF
"$palpad_bin" --config "$dir/palpad.yaml" --replay "$capture" >"$dir/replayed.json" 2>"$dir/replay.err" ||
  fail "palpad --replay exited $?: $(grep 'palpad:' "$dir/replay.err")"
python3 - "$dir/result.json" "$dir/replayed.json" <<'EOF' || fail "the replay's outcome differs from the run's"
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
keys = ["status", "reason", "label", "mass", "com", "pad", "stiffness", "friction", "warnings"]
different = [k for k in keys if a.get(k) != b.get(k)]
for k in different:
    print(f"{k}: recorded {a.get(k)!r}, replayed {b.get(k)!r}", file=sys.stderr)
print(f"recorded and replayed: {a['status']} {a.get('reason') or ''}")
sys.exit(1 if different else 0)
EOF
