"""The satrack the benchmark scripts talk to: one already running, or a
release build started for the run and stopped after it."""

import contextlib
import http.client
import os
import subprocess
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


@contextlib.contextmanager
def served(url, port):
    """Yields (url, process): `url` with no process when it is given, or else a
    target/release/satrack started on 127.0.0.1:`port`, once it answers."""
    if url is not None:
        yield url, None
        return
    binary = os.path.join(ROOT, "target/release/satrack")
    server = subprocess.Popen([binary, "--bind", f"127.0.0.1:{port}"], stdout=subprocess.DEVNULL,
                              stderr=subprocess.DEVNULL)
    try:
        for _ in range(100):
            try:
                http.client.HTTPConnection("127.0.0.1", port, timeout=1).request("GET", "/healthz")
                break
            except OSError:
                time.sleep(0.05)
        yield f"http://127.0.0.1:{port}", server
    finally:
        server.terminate()
        server.wait(timeout=10)
