#!/usr/bin/env bash
# Gpsd.TakesTheBridgesSentences: gpsd (Debian's, the first program a Linux
# user points at an NMEA feed) reads nomoto-nmea's TCP feed of a lockstep
# zigzag; its client `gpspipe -w` reads back, for every tick, the position
# (RMC, GGA), course and speed (VTG, RMC) and the heading (HDT), each equal to
# the run's within the sentences' printed precision. gpsd 3.22 (Debian 12)
# takes HDT only from a GNSS talker (a satellite compass's $GPHDT; its lexer
# drops the gyro's $HEHDT): the bridge is given --talkers heading=GP here
# (README, "Marine equipment"). Runs inside a private network namespace
# (ctest: scripts/netns-run).
#   tests/gpsd_test.sh SOURCE_DIR BUILD_DIR
set -euo pipefail
src=$1; build=$2
command -v gpsd > /dev/null && command -v gpspipe > /dev/null ||
  { echo "FAILED: no gpsd or gpspipe: run scripts/setup (it installs gpsd and gpsd-clients)"; exit 1; }
d=$(mktemp -d)
trap 'kill $(jobs -p) 2>/dev/null || true; wait 2>/dev/null || true; rm -rf "$d"' EXIT
# every sentence at every tick, so that every tick is reported
"$build/nomoto-nmea" --clock lockstep --tcp 10110 --rates hdt=10,rmc=10,gga=10,vtg=10 --talkers heading=GP \
  --start 59.9,10.7 2> "$d/nmea.err" &
nmea=$!
for _ in $(seq 1 300); do grep -q "listening\|TCP" "$d/nmea.err" && break; sleep 0.1; done
# -N foreground, -n no wait for a client, -b read-only (never writes to its source)
gpsd -N -n -b -S 2947 -F "$d/gpsd.sock" tcp://127.0.0.1:10110 > "$d/gpsd.log" 2>&1 &
for _ in $(seq 1 600); do grep -q "TCP client connected" "$d/nmea.err" && break; sleep 0.1; done
grep -q "TCP client connected" "$d/nmea.err" || { echo "FAILED: gpsd never connected"; tail -20 "$d/gpsd.log"; exit 1; }
gpspipe -w 127.0.0.1:2947 > "$d/pipe.json" 2> "$d/gpspipe.err" &
for _ in $(seq 1 600); do grep -q '"class":"WATCH"' "$d/pipe.json" && break; sleep 0.1; done
grep -q '"class":"WATCH"' "$d/pipe.json" || { echo "FAILED: gpspipe never watched"; cat "$d/gpspipe.err"; exit 1; }
# --wait-nmea: the ship waits for the bridge's ack of each tick, so a bridge
# descheduled under load never falls behind the loop (LCM keeps 30 messages)
"$build/nomoto" run --processes --clock lockstep --wait-nmea --ship "$src/ships/nomoto_freighter.toml" --law hysteresis \
  --delta 10 --psi 10 --duration 120 --csv "$d/run.csv" > /dev/null
wait "$nmea"
# the last tick's report (t = 120 s) is there once gpsd has read the feed to its end
for _ in $(seq 1 600); do grep -q '"class":"TPV".*"time":"2027-01-01T00:02:00.000Z"' "$d/pipe.json" && break; sleep 0.1; done
python3 - "$d/run.csv" "$d/pipe.json" <<'PY'
import csv, json, math, sys
from datetime import datetime, timezone
rows = list(csv.DictReader(open(sys.argv[1])))
reports = [json.loads(l) for l in open(sys.argv[2]) if l.startswith("{")]
R = 6371000.0
# the run dead reckoned here, as the bridge does (trapezoid on the tangent plane)
pos, x, y = [(59.9, 10.7)], 0.0, 0.0
for a, b in zip(rows, rows[1:]):
    h = float(b["t_s"]) - float(a["t_s"])
    pa, pb = math.radians(float(a["heading_deg"])), math.radians(float(b["heading_deg"]))
    x += 0.5 * h * (float(a["speed_mps"]) * math.cos(pa) + float(b["speed_mps"]) * math.cos(pb))
    y += 0.5 * h * (float(a["speed_mps"]) * math.sin(pa) + float(b["speed_mps"]) * math.sin(pb))
    pos.append((59.9 + math.degrees(x / R), 10.7 + math.degrees(y / (R * math.cos(math.radians(59.9))))))
epoch = datetime(2027, 1, 1, tzinfo=timezone.utc)
def tick(tpv):
    t = datetime.strptime(tpv["time"], "%Y-%m-%dT%H:%M:%S.%fZ").replace(tzinfo=timezone.utc)
    return round((t - epoch).total_seconds() * 10)
def adiff(a, b):
    return abs((a - b + 180) % 360 - 180)
tpvs = [r for r in reports if r.get("class") == "TPV" and r.get("mode", 0) >= 2 and "time" in r]
atts = [r for r in reports if r.get("class") == "ATT" and "heading" in r]
bad = []
# tolerances: the sentences' precision (lat/lon 0.0001 minute, course 0.01 deg,
# speed 0.01 kn, heading 0.01 deg: half of it, plus gpsd's own rounding)
for r in tpvs:
    k = tick(r)
    if not 0 <= k < len(rows):
        bad.append(f"TPV at an unknown time {r['time']}"); continue
    row, (lat, lon) = rows[k], pos[k]
    if abs(r["lat"] - lat) > 3e-6 or abs(r["lon"] - lon) > 6e-6:
        bad.append(f"t = {k / 10} s: position {r['lat']}, {r['lon']} against {lat:.7f}, {lon:.7f}")
    if adiff(r["track"], float(row["heading_deg"]) % 360) > 0.0051:
        bad.append(f"t = {k / 10} s: track {r['track']} against course {float(row['heading_deg']) % 360:.4f}")
    if abs(r["speed"] - float(row["speed_mps"])) > 0.0031:
        bad.append(f"t = {k / 10} s: speed {r['speed']} against {row['speed_mps']}")
ticks = sorted({tick(r) for r in tpvs})
if ticks != list(range(len(rows))):
    bad.append(f"TPVs for {len(ticks)} of {len(rows)} ticks")
# the heading: one ATT a tick, in order
if len(atts) != len(rows):
    bad.append(f"{len(atts)} ATT reports for {len(rows)} ticks")
for k, (r, row) in enumerate(zip(atts, rows)):
    if adiff(r["heading"], float(row["heading_deg"]) % 360) > 0.0051:
        bad.append(f"t = {k / 10} s: heading {r['heading']} against {float(row['heading_deg']) % 360:.4f}")
if bad:
    print("FAILED: gpsd's reports differ from the run:\n  " + "\n  ".join(bad[:20]))
    sys.exit(1)
last = tpvs[-1]
print(f"gpsd reported all {len(rows)} ticks (TPV and ATT) as the run: the last at {last['lat']:.7f}, {last['lon']:.7f}, "
      f"track {last['track']}, speed {last['speed']} m/s, heading {atts[-1]['heading']}")
PY
