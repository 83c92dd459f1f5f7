#!/usr/bin/env python3
"""Reads a nomoto recording with LCM's own Python log reader (lcm.EventLog)
and nomoto's generated Python types, and plots the heading against ship time.

    PYTHONPATH=build/lcmtypes/python build/venv/bin/python \\
        examples/python/plot_heading.py run.lcmlog heading.png

(scripts/python-env makes the venv; the build generates the types.) The plot
is drawn by gnuplot. Prints one line: the ticks read, the ship's source and
the last tick's time and heading.

Like `nomoto convert`, it keeps one SHIP_STATE source (the one with the most
states; a recording of one run has one) and drops repeats of a tick.
"""
import math
import struct
import subprocess
import sys
from collections import defaultdict

import lcm
from nomoto import ship_state_t


def read_states(path):
    by_source = defaultdict(dict)  # source -> {tick: (t_sim, heading_deg)}
    log = lcm.EventLog(path, "r")
    for event in log:
        if event.channel != "SHIP_STATE":
            continue
        try:
            m = ship_state_t.decode(event.data)
        except (ValueError, struct.error):  # not a ship_state_t (wrong fingerprint, truncated)
            continue
        if not (math.isfinite(m.t_sim) and math.isfinite(m.heading)):
            continue
        by_source[m.source].setdefault(m.seq, (m.t_sim, math.degrees(m.heading)))
    if not by_source:
        raise SystemExit(f"{path}: no SHIP_STATE messages")
    source = max(by_source, key=lambda s: len(by_source[s]))
    ticks = by_source[source]
    return source, [ticks[k] for k in sorted(ticks)]


def plot(rows, png, title):
    script = "\n".join([
        "set terminal pngcairo size 900,500",
        f"set output '{png}'",
        f"set title '{title}' noenhanced",
        "set xlabel 't [s]'",
        "set ylabel 'heading [deg]'",
        "set grid",
        "plot '-' with lines lw 2 title 'heading'",
    ] + [f"{t:.6f} {h:.6f}" for t, h in rows] + ["e", ""])
    subprocess.run(["gnuplot"], input=script, text=True, check=True)


def main():
    if len(sys.argv) != 3:
        raise SystemExit("usage: plot_heading.py RUN.lcmlog OUT.png")
    source, rows = read_states(sys.argv[1])
    plot(rows, sys.argv[2], f"{sys.argv[1]}: SHIP_STATE source {source}")
    t, h = rows[-1]
    print(f"{len(rows)} ticks of source {source}; last t = {t:.6f} s, heading = {h:.6f} deg -> {sys.argv[2]}")


if __name__ == "__main__":
    main()
