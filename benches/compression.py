#!/usr/bin/env python3
"""Compressed answers over HTTP on loopback: size and time of gzip and br against identity.

Two answers, each asked for with no Accept-Encoding, with `gzip` and with `br`:
  * the whole 8,109-object catalog at one time as GeoJSON (/v1/positions);
  * a 100,000-sample ISS ephemeris at 1 s as JSON (/v1/ephemeris).
The time is the full round trip (request out, whole body in, not decoded) to a
release server on 127.0.0.1, median of a fixed number of repetitions; on
loopback it shows what compressing costs the server, not what it saves on a
real network. gzip is checked to decode to the identity bytes (the Rust tests
check br too).

Usage:
  cargo build --release && python3 benches/compression.py   # starts the server itself
  python3 benches/compression.py --url http://127.0.0.1:8080  # or uses a running one
Needs only the Python standard library.
"""

import argparse
import gzip
import http.client
import json
import os
import statistics
import time
import urllib.parse

from served import served

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CATALOG = os.path.join(ROOT, "tests/fixtures/catalog/active-2023-07-04.txt")
ISS = ("1 25544U 98067A   23186.10968024 -.00120065  00000+0 -21640-2 0  9990\n"
       "2 25544  51.6388 239.6867 0000584  94.6274 310.4783 15.49533251404577")
ENCODINGS = ("identity", "gzip", "br")


def post(url, path, body, encoding):
    parsed = urllib.parse.urlparse(url)
    assert parsed.hostname in ("127.0.0.1", "localhost", "::1"), "loopback only"
    connection = http.client.HTTPConnection(parsed.hostname, parsed.port, timeout=120)
    headers = {"content-type": "application/json"}
    if encoding != "identity":
        headers["accept-encoding"] = encoding
    connection.request("POST", path, body=body, headers=headers)
    response = connection.getresponse()
    payload = response.read()
    assert response.status == 200, (response.status, payload[:300])
    assert response.getheader("content-encoding", "identity") == encoding, response.getheaders()
    connection.close()
    return payload


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--url", help="a running satrack (default: start target/release/satrack)")
    parser.add_argument("--repetitions", type=int, default=9)
    args = parser.parse_args()
    with served(args.url, 18766) as (url, server):
        answers = [
            ("whole-catalog GeoJSON (/v1/positions)", "/v1/positions",
             {"tle": open(CATALOG).read(), "time": "2023-07-05T12:00:00Z"}),
            ("100,000-sample ephemeris (/v1/ephemeris)", "/v1/ephemeris",
             {"tle": ISS, "start": "2023-07-05T00:00:00Z", "stop": "2023-07-06T03:46:39Z", "step_s": 1}),
        ]
        print("| answer | encoding | bytes | × identity | median time | × identity |")
        print("|---|---|---|---|---|---|")
        for name, path, body in answers:
            data = json.dumps(body).encode()
            identity = post(url, path, data, "identity")
            assert gzip.decompress(post(url, path, data, "gzip")) == identity
            # Interleaved, so that the machine's load drifts alike for all three.
            times = {encoding: [] for encoding in ENCODINGS}
            sizes = {}
            for _ in range(args.repetitions):
                for encoding in ENCODINGS:
                    start = time.perf_counter()
                    sizes[encoding] = len(post(url, path, data, encoding))
                    times[encoding].append(time.perf_counter() - start)
            base_size, base_time = sizes["identity"], statistics.median(times["identity"])
            for encoding in ENCODINGS:
                median = statistics.median(times[encoding])
                print(f"| {name} | {encoding} | {sizes[encoding]:,} | {sizes[encoding] / base_size:.2f} "
                      f"| {median * 1e3:.0f} ms | {median / base_time:.2f} |")


if __name__ == "__main__":
    main()
