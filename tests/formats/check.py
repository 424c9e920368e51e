#!/usr/bin/env python3
"""Reads satrack's text formats back with independent parsers and compares
them with the JSON answer to the same request.

    python3 tests/formats/check.py http://127.0.0.1:8080

It starts nothing: it is handed the URL of a running server. CSV is read by
Python's csv module and by pandas, OEM by the PyPI `oem` package, iCalendar
by `icalendar`, CDM by `ccsds-ndm`. Numbers in CSV and OEM must equal the JSON's exactly (both
print the shortest text that reads back as the same double); the calendar
prints times to the second and angles to 0.1 degree, and is held to that.
"""

import csv
import datetime as dt
import io
import json
import math
import re
import sys
import tempfile
import urllib.request

import icalendar
import pandas
from ccsds_ndm.ndm_kvn_io import NdmKvnIo
from oem import OrbitEphemerisMessage

ISS = (
    "ISS (ZARYA)\n"
    "1 25544U 98067A   23186.10968024 -.00120065  00000+0 -21640-2 0  9990\n"
    "2 25544  51.6388 239.6867 0000584  94.6274 310.4783 15.49533251404577"
)
MERIDIAN_7 = (
    "MERIDIAN 7\n"
    "1 40296U 14069A   23185.47041009 -.00000155  00000+0  00000+0 0  9995\n"
    "2 40296  63.6127 339.5984 7126346 273.6989  14.7283  2.00604662 63585"
)
PORTO_ALEGRE = {"lat_deg": -30.0346, "lon_deg": -51.2177, "alt_m": 10}
PARIS = {"lat_deg": 48.85, "lon_deg": 2.35, "alt_m": 35}

URL = sys.argv[1].rstrip("/") if len(sys.argv) > 1 else "http://127.0.0.1:8080"
results = {"passed": 0, "failed": 0}


def post(path, body):
    """The status, headers and body of a POST of `body` as JSON."""
    request = urllib.request.Request(
        URL + path, data=json.dumps(body).encode(), headers={"Content-Type": "application/json"}
    )
    with urllib.request.urlopen(request, timeout=120) as response:
        return response.status, response.headers, response.read()


def answers(path, body, fmt, media_type, extension):
    """The JSON answer and the `fmt` answer to `body`, the latter's headers checked."""
    status, _, raw = post(path, body)
    assert status == 200, (path, status)
    status, headers, text = post(path, {**body, "format": fmt})
    assert status == 200, (path, fmt, status)
    assert headers["Content-Type"] == media_type, headers["Content-Type"]
    disposition = headers["Content-Disposition"]
    assert re.fullmatch(r'attachment; filename="[A-Za-z0-9._-]+\.' + extension + '"', disposition), disposition
    return json.loads(raw), text


def check(name):
    """Runs the decorated check, counting it."""

    def run(function):
        try:
            function()
        except Exception as error:  # every failure is reported, then counted
            results["failed"] += 1
            print(f"FAIL {name}: {type(error).__name__}: {error}")
        else:
            results["passed"] += 1
            print(f"ok   {name}")
        return function

    return run


def same(a, b, what):
    assert a == b, f"{what}: {a!r} != {b!r}"


def rfc3339(text):
    return dt.datetime.fromisoformat(text.replace("Z", "+00:00"))


EPHEMERIS = {
    "tle": ISS,
    "start": "2023-07-05T00:00:00Z",
    "stop": "2023-07-05T02:00:00Z",
    "step_s": 20,
    "observer": PORTO_ALEGRE,
    "standard_magnitude": -1.8,
    "frequency_hz": 437.8e6,
}
EPHEMERIS_COLUMNS = {
    "x_teme_km": ("position_teme_km", 0),
    "y_teme_km": ("position_teme_km", 1),
    "z_teme_km": ("position_teme_km", 2),
    "vx_teme_km_s": ("velocity_teme_km_s", 0),
    "vy_teme_km_s": ("velocity_teme_km_s", 1),
    "vz_teme_km_s": ("velocity_teme_km_s", 2),
    "x_ecef_km": ("position_ecef_km", 0),
    "y_ecef_km": ("position_ecef_km", 1),
    "z_ecef_km": ("position_ecef_km", 2),
    "vx_ecef_km_s": ("velocity_ecef_km_s", 0),
    "vy_ecef_km_s": ("velocity_ecef_km_s", 1),
    "vz_ecef_km_s": ("velocity_ecef_km_s", 2),
}
SCALARS = [
    "lat_deg",
    "lon_deg",
    "alt_km",
    "azimuth_deg",
    "elevation_deg",
    "range_km",
    "range_rate_km_s",
    "sunlit_fraction",
    "sun_elevation_deg",
    "phase_angle_deg",
    "magnitude",
    "doppler_factor",
    "doppler_shift_hz",
    "received_frequency_hz",
    "uplink_frequency_hz",
]


def json_value(point, column):
    if column in EPHEMERIS_COLUMNS:
        key, i = EPHEMERIS_COLUMNS[column]
        return point[key][i]
    return point[column]


def csv_rows(text):
    """The records of a CSV text by Python's csv module, after checking RFC 4180's CRLF."""
    decoded = text.decode("utf-8")
    assert decoded.endswith("\r\n") and "\n" not in decoded.replace("\r\n", ""), "CRLF line ends"
    return list(csv.DictReader(io.StringIO(decoded, newline="")))


def number(text):
    return None if text == "" else float(text)


@check("ephemeris CSV: csv module, every value the JSON's")
def ephemeris_csv():
    answer, text = answers("/v1/ephemeris", EPHEMERIS, "csv", "text/csv; charset=utf-8; header=present", "csv")
    rows = csv_rows(text)
    points = answer["points"]
    same(len(rows), len(points), "rows")
    for row, point in zip(rows, points):
        same(row["time_utc"], point["time"], "time")
        same(row["illumination"], point["illumination"], "illumination")
        for column in list(EPHEMERIS_COLUMNS) + SCALARS:
            same(number(row[column]), json_value(point, column), column)


@check("ephemeris CSV: pandas, every value the JSON's")
def ephemeris_pandas():
    answer, text = answers("/v1/ephemeris", EPHEMERIS, "csv", "text/csv; charset=utf-8; header=present", "csv")
    frame = pandas.read_csv(io.BytesIO(text))
    points = answer["points"]
    same(len(frame), len(points), "rows")
    times = pandas.to_datetime(frame["time_utc"], utc=True)
    for i, point in enumerate(points):
        same(times[i].to_pydatetime(), rfc3339(point["time"]), "time")
        for column in list(EPHEMERIS_COLUMNS) + SCALARS:
            value = frame[column][i]
            expected = json_value(point, column)
            if expected is None:
                assert math.isnan(value), f"{column}: null is empty"
            else:
                same(float(value), expected, column)


@check("ephemeris OEM: the oem package, TEME states the JSON's")
def ephemeris_oem():
    times = ["2023-07-05T00:02:00Z", "2023-07-05T00:00:00.25Z", "2023-07-05T00:01:00Z", "2023-07-05T00:02:00Z"]
    body = {"tle": ISS, "times": times}
    answer, text = answers("/v1/ephemeris", body, "oem", "text/plain; charset=us-ascii", "oem")
    with tempfile.NamedTemporaryFile(suffix=".oem") as file:
        file.write(text)
        file.flush()
        message = OrbitEphemerisMessage.open(file.name)
    segments = list(message)
    same(len(segments), 1, "segments")
    metadata = segments[0].metadata
    for key, value in [
        ("OBJECT_NAME", "ISS (ZARYA)"),
        ("OBJECT_ID", "1998-067A"),
        ("CENTER_NAME", "EARTH"),
        ("REF_FRAME", "TEME"),
        ("TIME_SYSTEM", "UTC"),
    ]:
        same(metadata[key], value, key)
    by_time = {point["time"]: point for point in answer["points"]}
    states = list(segments[0].states)
    same(len(states), len(by_time), "one state per distinct time")
    for state, time in zip(states, sorted(by_time, key=rfc3339)):
        point = by_time[time]
        same(str(state.epoch)[:23], time[:23], "epoch")
        same([float(x) for x in state.position], point["position_teme_km"], "position")
        same([float(x) for x in state.velocity], point["velocity_teme_km_s"], "velocity")


PASSES = {
    "tle": ISS,
    "observers": [{"id": "poa", **PORTO_ALEGRE}, {"id": "paris, rive \"gauche\"; 5e", **PARIS}],
    "start": "2023-07-05T00:00:00Z",
    "duration_s": 172800,
    "standard_magnitude": -1.8,
}


def pass_columns_match(row, pass_, what):
    for column, key in [("aos_utc", "aos"), ("tca_utc", "tca"), ("los_utc", "los")]:
        same(row[column], pass_[key], f"{what} {column}")
    for key in ["max_elevation_deg", "aos_azimuth_deg", "tca_azimuth_deg", "los_azimuth_deg", "duration_s"]:
        same(number(row[key]), pass_[key], f"{what} {key}")
    same(row["aos_at_window_start"], str(pass_["aos_at_window_start"]).lower(), what)
    visibility = pass_["visibility"]
    same(row["visibility"], visibility["type"], f"{what} visibility")
    for end in ["aos", "tca", "los"]:
        same(number(row[f"sun_elevation_{end}_deg"]), visibility["sun_elevation_deg"][end], f"{what} sun {end}")
    windows = visibility["windows"]
    same(int(row["visible_windows"]), len(windows), f"{what} windows")
    same(row["visible_start_utc"], windows[0]["start"] if windows else "", f"{what} visible start")
    same(row["visible_end_utc"], windows[-1]["end"] if windows else "", f"{what} visible end")
    same(row["shadow_entry_utc"], visibility["shadow_entry"] or "", f"{what} shadow entry")
    same(row["shadow_exit_utc"], visibility["shadow_exit"] or "", f"{what} shadow exit")
    if "brightest_magnitude" in row:
        magnitudes = [w["brightest_magnitude"] for w in windows if w["brightest_magnitude"] is not None]
        same(number(row["brightest_magnitude"]), min(magnitudes) if magnitudes else None, f"{what} magnitude")


@check("passes CSV: csv module and pandas, every pass the JSON's")
def passes_csv():
    answer, text = answers("/v1/passes", PASSES, "csv", "text/csv; charset=utf-8; header=present", "csv")
    rows = csv_rows(text)
    passes = answer["passes"]
    assert len(passes) > 10
    same(len(rows), len(passes), "rows")
    for row, pass_ in zip(rows, passes):
        same(row["station_id"], pass_["station_id"], "station_id")
        same(row["name"], answer["name"], "name")
        pass_columns_match(row, pass_, pass_["aos"])
    frame = pandas.read_csv(io.BytesIO(text), keep_default_na=False)
    same(list(frame["station_id"]), [p["station_id"] for p in passes], "station_id by pandas")
    same(list(frame["max_elevation_deg"]), [p["max_elevation_deg"] for p in passes], "max elevation by pandas")


CATALOG = {
    "tle": f"{ISS}\n{MERIDIAN_7}\nBROKEN\n1 1\n2 2",
    "strict": False,
    "observer": PORTO_ALEGRE,
    "start": "2023-07-05T00:00:00Z",
}


@check("catalog passes CSV: every pass and failed set the JSON's")
def catalog_passes_csv():
    answer, text = answers("/v1/catalog-passes", CATALOG, "csv", "text/csv; charset=utf-8; header=present", "csv")
    rows = csv_rows(text)
    passes, errors = answer["passes"], answer["errors"]
    same(len(rows), len(passes) + len(errors), "rows")
    for row, pass_ in zip(rows, passes):
        same(int(row["index"]), pass_["index"], "index")
        same(row["name"], pass_["name"], "name")
        same(int(row["norad_id"]), pass_["norad_id"], "norad_id")
        pass_columns_match(row, pass_, pass_["aos"])
        same(row["error"], "", "no error")
    for row, error in zip(rows[len(passes) :], errors):
        same(int(row["index"]), error["index"], "failed index")
        same(number(row["error_line"]), error.get("line"), "failed line")
        same(row["error"], error["reason"], "reason")


@check("positions CSV: csv module and pandas, every satellite the JSON's")
def positions_csv():
    body = {
        "tle": CATALOG["tle"],
        "strict": False,
        "time": "2023-07-05T00:00:00Z",
        "observer": PORTO_ALEGRE,
        "frequency_hz": 437.8e6,
    }
    answer, text = answers("/v1/positions", body, "csv", "text/csv; charset=utf-8; header=present", "csv")
    rows = csv_rows(text)
    features, errors = answer["features"], answer["errors"]
    same(len(rows), len(features) + len(errors), "rows")
    for row, feature in zip(rows, features):
        properties = feature["properties"]
        same(number(row["lon_deg"]), feature["geometry"]["coordinates"][0], "lon")
        same(number(row["lat_deg"]), feature["geometry"]["coordinates"][1], "lat")
        same(row["name"], properties["name"], "name")
        same(row["illumination"], properties["illumination"], "illumination")
        for key in ["alt_km", "azimuth_deg", "elevation_deg", "range_km", "range_rate_km_s", "sunlit_fraction",
                    "doppler_factor", "doppler_shift_hz", "received_frequency_hz", "uplink_frequency_hz"]:
            same(number(row[key]), properties[key], key)
    same(rows[-1]["error"], errors[-1]["reason"], "reason")
    frame = pandas.read_csv(io.BytesIO(text))
    same(list(frame["alt_km"][: len(features)]), [f["properties"]["alt_km"] for f in features], "alt by pandas")


def calendar_matches(answer_passes, text, station_of, name_of):
    calendar = icalendar.Calendar.from_ical(text)
    events = list(calendar.walk("VEVENT"))
    same(len(events), len(answer_passes), "events")
    uids = set()
    for event, pass_ in zip(events, answer_passes):
        aos, los = rfc3339(pass_["aos"]), rfc3339(pass_["los"])
        start, end = event.decoded("DTSTART"), event.decoded("DTEND")
        same(start, aos.replace(microsecond=0), "DTSTART is AOS to the second")
        assert dt.timedelta(0) <= end - los < dt.timedelta(seconds=1), ("DTEND is LOS rounded up", end, los)
        assert event.decoded("DTSTAMP").tzinfo is not None
        uids.add(str(event["UID"]))
        summary = str(event["SUMMARY"])
        same(summary, f"{name_of(pass_)} pass, max {pass_['max_elevation_deg']:.1f}°", "summary")
        description = str(event["DESCRIPTION"])
        assert f" over {station_of(pass_)}\n" in description, description
        same(
            re.search(r"Max elevation: (-?[\d.]+)°", description).group(1),
            f"{pass_['max_elevation_deg']:.1f}",
            "max elevation",
        )
        for end_name in ["AOS", "TCA", "LOS"]:
            match = re.search(end_name + r": (\d\d:\d\d:\d\d) UTC, azimuth ([\d.]+)°", description)
            key = end_name.lower()
            same(match.group(1), pass_[key][11:19], f"{end_name} time")
            same(match.group(2), f"{pass_[f'{key}_azimuth_deg']:.1f}", f"{end_name} azimuth")
        visibility = pass_["visibility"]
        assert f"Visibility: {visibility['type']}" in description, description
        shown = re.findall(r"Visible from (\S+) UTC to (\S+) UTC, highest ([\d.]+)°", description)
        same(
            shown,
            [(w["start"][11:19], w["end"][11:19], f"{w['highest_elevation_deg']:.1f}") for w in visibility["windows"]],
            "visible windows",
        )
    same(len(uids), len(events), "one UID per event")
    return uids


@check("passes iCalendar: icalendar, every event the JSON's pass, UIDs that stay")
def passes_ics():
    answer, text = answers("/v1/passes", PASSES, "ics", "text/calendar; charset=utf-8", "ics")
    for line in text.split(b"\r\n"):
        assert len(line) <= 75, f"a line of {len(line)} octets"
    uids = calendar_matches(answer["passes"], text, lambda p: p["station_id"], lambda p: answer["name"])
    _, again = answers("/v1/passes", PASSES, "ics", "text/calendar; charset=utf-8", "ics")
    same({str(e["UID"]) for e in icalendar.Calendar.from_ical(again).walk("VEVENT")}, uids, "the same UIDs again")


@check("catalog passes iCalendar: icalendar, every event the JSON's pass")
def catalog_passes_ics():
    answer, text = answers("/v1/catalog-passes", CATALOG, "ics", "text/calendar; charset=utf-8", "ics")
    where = f"{PORTO_ALEGRE['lat_deg']},{PORTO_ALEGRE['lon_deg']}"
    calendar_matches(answer["passes"], text, lambda p: where, lambda p: p["name"])


CONJUNCTIONS = {
    "tle": (
        "IRIDIUM 33\n"
        "1 24946U 97051C   09040.78448243  .00000153  00000-0  47668-4 0  9994\n"
        "2 24946  86.3994 121.7028 0002288  85.1644 274.9812 14.34219863597336\n"
        "COSMOS 2251\n"
        "1 22675U 93036A   09040.49834364 -.00000001  00000-0  95251-5 0  9996\n"
        "2 22675  74.0355  19.4646 0016027  98.7014 261.5952 14.31135643817415"
    ),
    "start": "2009-02-10T16:00:00Z",
    "duration_s": 7200,
    "threshold_km": 50,
}


def cdm_messages(orientation):
    body = {**CONJUNCTIONS, "earth_orientation": orientation}
    answer, text = answers("/v1/conjunctions", body, "cdm", "text/plain; charset=us-ascii", "cdm")
    text = text.decode("ascii")
    said = "(EOP measured)" if orientation == "iers" else "UT1 = UTC, polar motion neglected"
    assert text.count(said) == 2 * text.count("CCSDS_CDM_VERS"), f"{orientation}: every object says {said}"
    messages = ["CCSDS_CDM_VERS" + m for m in text.split("CCSDS_CDM_VERS")[1:]]
    same(len(messages), len(answer["conjunctions"]), "one CDM per conjunction")
    assert len(messages) == 3, len(messages)

    def close(a, b, what):
        assert math.isclose(a, b, rel_tol=1e-12, abs_tol=1e-9), f"{what}: {a} against {b}"

    for message, c in zip(messages, answer["conjunctions"]):
        cdm = NdmKvnIo().from_string(message)
        data = cdm.body.relative_metadata_data
        same(str(data.tca), c["tca"].rstrip("Z"), "TCA")
        close(data.miss_distance.value, c["miss_distance_km"] * 1e3, "miss distance, m")
        close(data.relative_speed.value, c["relative_speed_km_s"] * 1e3, "relative speed, m/s")
        rtn = [data.relative_state_vector.relative_position_r, data.relative_state_vector.relative_position_t,
               data.relative_state_vector.relative_position_n]
        for value, km in zip(rtn, c["miss_ric_km"]):
            close(value.value, km * 1e3, "relative position RTN, m")
        close(float(data.collision_probability), c["probability"], "probability")
        same(str(getattr(data.collision_probability_method, "value", data.collision_probability_method)), "FOSTER-1992", "method")
        for segment, party in zip(cdm.body.segment, [c["primary"], c["secondary"]]):
            same(segment.metadata.object_designator, str(party["norad_id"]), "designator")
            same(segment.metadata.object_name, party["name"], "name")
            state = segment.data.state_vector
            itrf = [state.x.value, state.y.value, state.z.value]
            # Earth-fixed: the TEME position turned, so its norm is the JSON's;
            # without EOP turned about z alone, so its z is too, and with them
            # tilted by the polar motion (under 1", 35 m at 7,000 km).
            close(math.hypot(*itrf), math.hypot(*party["position_teme_km"]), "|r|, km")
            if orientation == "none":
                close(itrf[2], party["position_teme_km"][2], "z, km")
            else:
                assert abs(itrf[2] - party["position_teme_km"][2]) < 0.035, ("z, km", itrf[2], party)
            sigma = CONJUNCTIONS.get("sigma_ric_km", [0.1, 0.3, 0.1])
            covariance = segment.data.covariance_matrix
            for term, s in zip([covariance.cr_r, covariance.ct_t, covariance.cn_n], sigma):
                close(term.value, (s * 1e3) ** 2, "assumed covariance, m**2")


@check("conjunctions CDM: ccsds-ndm, every message the JSON's conjunction, in ITRF and without EOP")
def conjunctions_cdm():
    for orientation in ["iers", "none"]:
        cdm_messages(orientation)


print(f"formats: {results['passed']} passed, {results['failed']} failed")
sys.exit(1 if results["failed"] else 0)
