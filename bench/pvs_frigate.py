#!/usr/bin/env python3
"""One hour of PythonVehicleSimulator's frigate (a nonlinear Nomoto ship) under
its own heading autopilot: 9 m/s, a 30 deg heading, 36,000 steps of 0.1 s,
through PVS's own simulate() loop (as its main.py runs it). Prints the wall
time in seconds and the final heading, for bench/vs_pvs.sh.

    bench/pvs_frigate.py PVS_CLONE
"""
import sys
import time

if len(sys.argv) != 2:
    sys.exit("usage: pvs_frigate.py PATH_OF_A_PythonVehicleSimulator_CLONE")
sys.path.insert(0, sys.argv[1] + "/src")
from python_vehicle_simulator.lib import simulate  # noqa: E402
from python_vehicle_simulator.vehicles import frigate  # noqa: E402

vehicle = frigate("headingAutopilot", 9.0, 30.0)
t0 = time.perf_counter()
_, sim = simulate(36000, 0.1, vehicle)
wall = time.perf_counter() - t0
print(f"{wall:.3f} s; final heading {sim[-1, 5] * 57.29577951308232:.3f} deg")
