"""Reads back Hamlib's rotator and rig after `satrack drive` and checks that
they ended where the drive's log says satrack last commanded them.

    python3 tests/drive/check.py DRIVE_LOG ROTCTLD_PORT RIGCTLD_PORT

The dummy rotator (rotctld -m 1) turns toward a command at a few degrees a
second, so its position is polled until it settles (two minutes at most).
"""
import re
import socket
import sys
import time


def ask(port, command):
    # The dummy daemons now and then reset a connection opened just after
    # the last one closed: ask again, three times at most.
    for attempt in range(3):
        try:
            return ask_once(port, command)
        except ConnectionError:
            if attempt == 2:
                raise
            time.sleep(0.5)


def ask_once(port, command):
    with socket.create_connection(("127.0.0.1", port), timeout=5) as s:
        s.sendall(command.encode() + b"\n")
        data = b""
        deadline = time.time() + 5
        while data.count(b"\n") < 2 and time.time() < deadline:
            try:
                chunk = s.recv(4096)
            except socket.timeout:
                break
            if not chunk:
                break
            data += chunk
        return data.decode().split()


def main():
    log, rot_port, rig_port = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
    text = open(log).read()
    points = re.findall(r"^rotctld P (\S+) (\S+) -> RPRT 0$", text, re.M)
    tunes = re.findall(r"^rigctld F (\d+) -> RPRT 0$", text, re.M)
    splits = re.findall(r"^rigctld I (\d+) -> RPRT 0$", text, re.M)
    assert "AOS" in text and "LOS" in text and "the stream ended" in text, "the drive did not follow a whole pass"
    assert len(points) > 100 and len(tunes) > 10 and len(splits) > 10, (len(points), len(tunes), len(splits))
    az, el = (float(v) for v in points[-1])
    deadline = time.time() + 120
    while True:
        answer = ask(rot_port, "p")
        position = (float(answer[0]), float(answer[1]))
        if abs(position[0] - az) < 0.015 and abs(position[1] - el) < 0.015:
            break
        assert time.time() < deadline, f"the rotator is at {position}, not at the last command {(az, el)}"
        time.sleep(1)
    frequency = int(float(ask(rig_port, "f")[0]))
    split = int(float(ask(rig_port, "i")[0]))
    assert frequency == int(tunes[-1]), (frequency, tunes[-1])
    assert split == int(splits[-1]), (split, splits[-1])
    print(f"hamlib: {len(points)} rotator and {len(tunes) + len(splits)} radio commands; "
          f"the rotator ended at {position} and the rig at {frequency} Hz (split {split} Hz), as commanded")


if __name__ == "__main__":
    main()
