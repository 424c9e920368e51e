#!/usr/bin/env python3
"""End-to-end benchmark: satrack over HTTP on loopback against python-sgp4 in-process.

For the same output, side by side in one run:
  * a 7-day ISS ground track at 10 s (60,481 samples) as GeoJSON;
  * the whole 8,109-object catalog at one time as a GeoJSON FeatureCollection.
satrack's side is the full HTTP round trip (request out, whole body in) to a
release server on 127.0.0.1. The python side is python-sgp4's C++ array API
(SatrecArray / sgp4_array), vectorised numpy frames (GMST-82, TEME->ECEF, WGS84
by Vermeille's closed form) and json.dumps, in-process.

Bounded: a fixed number of repetitions of each, loopback only. Usage:
  cargo build --release && python3 benches/e2e.py            # starts the server itself
  python3 benches/e2e.py --url http://127.0.0.1:8080         # or uses a running one
Needs: pip install sgp4 numpy.
"""

import argparse
import http.client
import json
import os
import statistics
import sys
import time
import urllib.parse

import numpy as np
from served import served
from sgp4.api import Satrec, SatrecArray, WGS72, jday

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CATALOG = os.path.join(ROOT, "tests/fixtures/catalog/active-2023-07-04.txt")
ISS = (
    "1 25544U 98067A   23186.10968024 -.00120065  00000+0 -21640-2 0  9990",
    "2 25544  51.6388 239.6867 0000584  94.6274 310.4783 15.49533251404577",
)
TRACK_START = (2023, 7, 5, 0, 0, 0.0)
TRACK_START_TEXT = "2023-07-05T00:00:00Z"
TRACK_STEP_S = 10.0
TRACK_SAMPLES = 60_481
CATALOG_TIME = (2023, 7, 5, 12, 0, 0.0)
CATALOG_TIME_TEXT = "2023-07-05T12:00:00Z"
A, F = 6378.137, 1.0 / 298.257223563
E2 = F * (2.0 - F)


def afspc(line1, line2):
    """A Satrec initialised in opsmode 'a' (AFSPC), as satrack's default.

    sgp4init() takes the epoch as one float of days since 1949 and keeps it as
    one Julian date, which rounds it to about 40 us (0.3 m along a LEO's track);
    the two-part epoch from the TLE is put back, as tests/fixtures/generate.py does.
    """
    s = Satrec.twoline2rv(line1, line2, WGS72)
    t = Satrec()
    t.sgp4init(WGS72, "a", s.satnum, s.jdsatepoch + s.jdsatepochF - 2433281.5, s.bstar, s.ndot, s.nddot,
               s.ecco, s.argpo, s.inclo, s.mo, s.no_kozai, s.nodeo)
    t.jdsatepoch, t.jdsatepochF = s.jdsatepoch, s.jdsatepochF
    return t


def gmst82(jd, fr):
    t = ((jd - 2451545.0) + fr) / 36525.0
    theta = 67310.54841 + (876600.0 * 3600.0 + 8640184.812866) * t + 0.093104 * t * t - 6.2e-6 * t ** 3
    return np.mod(np.radians(theta / 240.0), 2.0 * np.pi)


def subpoints(r, jd, fr):
    """TEME positions (n x 3) to longitude, geodetic latitude (deg) and height (km)."""
    g = gmst82(jd, fr)
    c, s = np.cos(g), np.sin(g)
    x = c * r[:, 0] + s * r[:, 1]
    y = -s * r[:, 0] + c * r[:, 1]
    z = r[:, 2]
    rho2 = x * x + y * y
    p = rho2 / A ** 2
    q = (1 - E2) / A ** 2 * z * z
    rr = (p + q - E2 * E2) / 6
    ss = E2 * E2 * p * q / (4 * rr ** 3)
    tt = np.cbrt(1 + ss + np.sqrt(ss * (2 + ss)))
    u = rr * (1 + tt + 1 / tt)
    v = np.sqrt(u * u + E2 * E2 * q)
    w = E2 * (u + v - q) / (2 * v)
    k = np.sqrt(u + v + w * w) - w
    d = k * np.sqrt(rho2) / (k + E2)
    lat = np.degrees(np.arctan2(z, d))
    lon = np.degrees(np.arctan2(y, x))
    alt = (k + E2 - 1) / k * np.sqrt(d * d + z * z)
    return lon, lat, alt


def python_track():
    sat = afspc(*ISS)
    jd0, fr0 = jday(*TRACK_START)
    offsets = np.arange(TRACK_SAMPLES) * (TRACK_STEP_S / 86400.0)
    jd = np.full(TRACK_SAMPLES, jd0)
    fr = fr0 + offsets
    e, r, _ = sat.sgp4_array(jd, fr)
    lon, lat, _ = subpoints(r, jd, fr)
    # Cut at the antimeridian as satrack does (linear crossing, same structure).
    parts, current = [], []
    for i in range(TRACK_SAMPLES):
        point = [float(lon[i]), float(lat[i])]
        if current and abs(point[0] - current[-1][0]) > 180.0:
            edge = 180.0 if point[0] < current[-1][0] else -180.0
            current.append([edge, point[1]])
            parts.append(current)
            current = [[-edge, point[1]]]
        current.append(point)
    parts.append(current)
    feature = {"type": "Feature", "geometry": {"type": "MultiLineString", "coordinates": parts},
               "properties": {"name": "ISS (ZARYA)", "norad_id": 25544, "samples": TRACK_SAMPLES}}
    return json.dumps({"type": "FeatureCollection", "features": [feature]})


def read_catalog():
    lines = [l.rstrip() for l in open(CATALOG) if l.strip()]
    return [(lines[i].strip(), lines[i + 1], lines[i + 2]) for i in range(0, len(lines), 3)]


def python_catalog(sets):
    sats = [afspc(l1, l2) for _, l1, l2 in sets]
    array = SatrecArray(sats)
    jd, fr = jday(*CATALOG_TIME)
    e, r, _ = array.sgp4(np.array([jd]), np.array([fr]))
    lon, lat, alt = subpoints(r[:, 0, :], jd, fr)
    features = [{"type": "Feature", "geometry": {"type": "Point", "coordinates": [float(lon[i]), float(lat[i])]},
                 "properties": {"index": i, "name": sets[i][0], "norad_id": sats[i].satnum, "alt_km": float(alt[i])}}
                for i in range(len(sats)) if e[i, 0] == 0]
    return json.dumps({"type": "FeatureCollection", "features": features})


class Client:
    def __init__(self, url):
        parsed = urllib.parse.urlparse(url)
        assert parsed.hostname in ("127.0.0.1", "localhost", "::1"), "loopback only"
        self.connection = http.client.HTTPConnection(parsed.hostname, parsed.port, timeout=60)

    def post(self, path, body):
        data = json.dumps(body).encode()
        self.connection.request("POST", path, body=data, headers={"content-type": "application/json"})
        response = self.connection.getresponse()
        payload = response.read()
        assert response.status == 200, (response.status, payload[:300])
        return payload


def timed(function, repetitions):
    times = []
    for _ in range(repetitions):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return statistics.median(times), min(times)


def peak_rss_kib(pid):
    with open(f"/proc/{pid}/status") as status:
        for line in status:
            if line.startswith("VmHWM:"):
                return int(line.split()[1])
    return None


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--url", help="a running satrack (default: start target/release/satrack)")
    parser.add_argument("--repetitions", type=int, default=15)
    args = parser.parse_args()
    with served(args.url, 18765) as (url, server):
        client = Client(url)
        sets = read_catalog()
        catalog_text = open(CATALOG).read()
        track_body = {"tle": "\n".join(ISS), "start": TRACK_START_TEXT, "duration_s": (TRACK_SAMPLES - 1) * TRACK_STEP_S,
                      "step_s": TRACK_STEP_S}
        catalog_body = {"tle": catalog_text, "time": CATALOG_TIME_TEXT}
        # Warm up both sides and check the outputs agree in size and content.
        ours_track = json.loads(client.post("/v1/ground-track", track_body))
        theirs_track = json.loads(python_track())
        ours_points = sum(len(p) for p in ours_track["features"][0]["geometry"]["coordinates"])
        theirs_points = sum(len(p) for p in theirs_track["features"][0]["geometry"]["coordinates"])
        assert abs(ours_points - theirs_points) <= 4, (ours_points, theirs_points)
        ours_catalog = json.loads(client.post("/v1/positions", catalog_body))
        theirs_catalog = json.loads(python_catalog(sets))
        assert len(ours_catalog["features"]) == len(theirs_catalog["features"]) == len(sets)
        worst = max(abs(a["geometry"]["coordinates"][1] - b["geometry"]["coordinates"][1])
                    for a, b in zip(ours_catalog["features"], theirs_catalog["features"]))
        print(f"catalog latitudes: worst difference {worst:.1e} deg", file=sys.stderr)
        assert worst < 1e-8, worst

        n = args.repetitions
        rows = [
            ("7-day ISS track at 10 s (60,481 samples)", timed(lambda: client.post("/v1/ground-track", track_body), n),
             timed(python_track, n)),
            ("catalog positions (8,109 objects)", timed(lambda: client.post("/v1/positions", catalog_body), n),
             timed(lambda: python_catalog(sets), n)),
        ]
        print(f"{'workload':44} {'satrack HTTP':>14} {'python-sgp4':>14} {'ratio':>7}")
        for name, (ours, ours_min), (theirs, theirs_min) in rows:
            print(f"{name:44} {ours * 1e3:11.1f} ms {theirs * 1e3:11.1f} ms {ours / theirs:7.2f}"
                  f"   (min {ours_min * 1e3:.1f} / {theirs_min * 1e3:.1f} ms)")
        if server is not None:
            print(f"server peak RSS after the runs: {peak_rss_kib(server.pid) / 1024:.1f} MiB")


if __name__ == "__main__":
    sys.exit(main())
