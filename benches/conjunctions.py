#!/usr/bin/env python3
"""The 8,109-object catalog screened all against all for a day at 5 km by
satrack, beside python-sgp4's SatrecArray propagating the same catalog at
10 s steps over the same day, in one run, and their ratio.

    cargo build --release --example screen_catalog
    pip install sgp4 numpy && python3 benches/conjunctions.py [rounds]

Each side's best of `rounds` (default 3) is reported. SatrecArray runs on one
core (it is not threaded); the screening on all of them.
"""

import pathlib
import re
import subprocess
import sys
import time

import numpy as np
from sgp4.api import WGS72, Satrec, SatrecArray, jday

ROOT = pathlib.Path(__file__).resolve().parent.parent
CATALOG = ROOT / "tests/fixtures/catalog/active-2023-07-04.txt"
EXAMPLE = ROOT / "target/release/examples/screen_catalog"


def satrec_array_seconds():
    lines = [line.rstrip("\n") for line in CATALOG.open() if line.strip()]
    sats = [
        Satrec.twoline2rv(lines[i], lines[i + 1], WGS72)
        for i in range(len(lines) - 1)
        if lines[i].startswith("1 ") and lines[i + 1].startswith("2 ")
    ]
    array = SatrecArray(sats)
    jd0, fr0 = jday(2023, 7, 4, 12, 0, 0)
    steps = 8640
    fr = fr0 + np.arange(steps) * 10.0 / 86400.0
    jd = np.full(steps, jd0)
    start = time.perf_counter()
    # 720 steps at a time keeps the arrays within a few hundred MB.
    for k in range(0, steps, 720):
        array.sgp4(jd[k : k + 720], fr[k : k + 720])
    return len(sats), time.perf_counter() - start


def screening_seconds():
    out = subprocess.run([str(EXAMPLE), "8109", "24"], check=True, capture_output=True, text=True).stdout
    match = re.search(r"(\d+) conjunctions.*, ([\d.]+) s$", out.splitlines()[0])
    return int(match.group(1)), float(match.group(2))


def main():
    rounds = int(sys.argv[1]) if len(sys.argv) > 1 else 3
    screen = min((screening_seconds() for _ in range(rounds)), key=lambda r: r[1])
    array = min((satrec_array_seconds() for _ in range(rounds)), key=lambda r: r[1])
    print(f"satrack screening, 8,109 objects, 24 h, 5 km: {screen[1]:.2f} s ({screen[0]} conjunctions)")
    print(f"python-sgp4 SatrecArray, {array[0]} sets x 8,640 steps (10 s): {array[1]:.2f} s")
    print(f"ratio: {screen[1] / array[1]:.3f}")


if __name__ == "__main__":
    main()
