"""Reads satrack's KML and CZML answers with independent parsers and checks
their values against the JSON (GeoJSON) answer to the same request.

KML is parsed by fastkml (strict), CZML validated packet by packet by czml3's
models; coordinates must agree to the printed precision (1e-7 degree, 1 mm)
and times exactly.

    python3 tests/formats/check_kml_czml.py http://127.0.0.1:8080

Needs `pip install fastkml czml3` (.ci/run pins the versions).
"""

import datetime
import json
import pathlib
import sys
import urllib.request
import warnings

import czml3
from fastkml import kml

# fastkml warns that lxml is missing (it only pretty-prints with it).
warnings.simplefilter("ignore", UserWarning)

ROOT = pathlib.Path(__file__).resolve().parents[2]
ISS = (
    "ISS (ZARYA)\n"
    "1 25544U 98067A   23186.10968024 -.00120065  00000+0 -21640-2 0  9990\n"
    "2 25544  51.6388 239.6867 0000584  94.6274 310.4783 15.49533251404577"
)
KML = "application/vnd.google-earth.kml+xml"
# Half the last printed decimal, and a little for the binary.
DEG = 0.5e-7 + 1e-12
MM = 0.5e-3 + 1e-9

checked = 0


def post(base, path, body):
    request = urllib.request.Request(
        base + path, json.dumps(body).encode(), {"content-type": "application/json"}
    )
    with urllib.request.urlopen(request, timeout=120) as reply:
        return reply.headers, reply.read()


def answers(base, path, body, fmt, content_type):
    """The JSON answer, and the answer in `fmt` with its headers checked."""
    _, plain = post(base, path, body)
    headers, encoded = post(base, path, dict(body, format=fmt))
    assert headers["content-type"] == content_type, (path, fmt, headers["content-type"])
    disposition = headers["content-disposition"]
    assert disposition.startswith("attachment; filename=") and disposition.endswith(f'.{fmt}"'), disposition
    return json.loads(plain), encoded


def close(got, want, tolerance, what):
    global checked
    checked += 1
    assert abs(got - want) <= tolerance, f"{what}: {got} against {want}"


def same_lon_lat(got, want, what):
    close(got[0], want[0], DEG, what + " longitude")
    close(got[1], want[1], DEG, what + " latitude")


def instant(text):
    return datetime.datetime.fromisoformat(text.replace("Z", "+00:00"))


def parse_kml(body):
    document = kml.KML.from_string(body, strict=True).features[0]
    assert type(document).__name__ == "Document", type(document)
    return document


def data(feature):
    return {d.name: d.value for d in feature.extended_data.elements}


def parse_czml(body):
    packets = json.loads(body)
    assert isinstance(packets, list) and packets[0]["id"] == "document", packets[:1]
    assert packets[0]["version"] == "1.0"
    document = czml3.Document(packets=[czml3.Packet(**packet) for packet in packets])
    assert len(document.packets) == len(packets)
    return packets


def check_ephemeris(base):
    body = {"tle": ISS, "start": "2023-07-05T00:00:00Z", "stop": "2023-07-05T03:00:00Z", "step_s": 20}
    plain, encoded = answers(base, "/v1/ephemeris", body, "kml", KML)
    points = plain["points"]
    placemarks = list(parse_kml(encoded).features)
    assert len(placemarks) == 1
    assert placemarks[0].name == "ISS (ZARYA)"
    assert data(placemarks[0])["norad_id"] == "25544"
    track = placemarks[0].kml_geometry
    assert type(track).__name__ == "Track", type(track)
    assert track.altitude_mode.value == "absolute"
    items = list(track.track_items)
    assert len(items) == len(points), (len(items), len(points))
    for item, point in zip(items, points):
        assert item.when.dt == instant(point["time"]), (item.when, point["time"])
        x, y, z = item.coord.coords[0]
        same_lon_lat((x, y), (point["lon_deg"], point["lat_deg"]), point["time"])
        close(z, point["alt_km"] * 1e3, MM, point["time"] + " height")

    plain, encoded = answers(base, "/v1/ephemeris", body, "czml", "application/vnd.cesium.czml+json")
    packets = parse_czml(encoded)
    satellite = packets[1]
    position = satellite["position"]
    assert position["referenceFrame"] == "FIXED" and position["interpolationAlgorithm"] == "LAGRANGE"
    epoch = instant(position["epoch"])
    assert satellite["availability"] == f"{points[0]['time']}/{points[-1]['time']}"
    samples = position["cartesian"]
    assert len(samples) == 4 * len(points)
    for k, point in enumerate(points):
        t, *xyz = samples[4 * k : 4 * k + 4]
        assert epoch + datetime.timedelta(seconds=t) == instant(point["time"]), (t, point["time"])
        for axis in range(3):
            close(xyz[axis], point["position_ecef_km"][axis] * 1e3, MM, point["time"] + " ECEF")


def lines_of(geojson):
    """The parts of each MultiLineString feature."""
    return [f["geometry"]["coordinates"] for f in geojson["features"] if f["geometry"]["type"] == "MultiLineString"]


def check_ground_track(base):
    for split in (False, True):
        body = {"tle": ISS, "start": "2023-07-05T00:00:00Z", "duration_s": 10800, "step_s": 60}
        body.update(points=True, split_by_illumination=split)
        plain, encoded = answers(base, "/v1/ground-track", body, "kml", KML)
        lines = lines_of(plain)
        assert sum(len(parts) for parts in lines) >= 2, "the track is cut at the antimeridian"
        placemarks = list(parse_kml(encoded).features)
        assert len(placemarks) == len(plain["features"])
        for placemark, parts in zip(placemarks, lines):
            geometry = placemark.geometry
            assert type(geometry).__name__ == "MultiLineString", type(geometry)
            geoms = list(geometry.geoms)
            assert len(geoms) == len(parts)
            for line, part in zip(geoms, parts):
                assert len(line.coords) == len(part)
                for got, want in zip(line.coords, part):
                    same_lon_lat(got, want, "track")
        for placemark, feature in zip(placemarks[len(lines) :], plain["features"][len(lines) :]):
            assert placemark.times.timestamp.dt == instant(feature["properties"]["time"])
            same_lon_lat(placemark.geometry.coords[0], feature["geometry"]["coordinates"], "sample")

        plain, encoded = answers(base, "/v1/ground-track", body, "czml", "application/vnd.cesium.czml+json")
        polylines = [p for p in parse_czml(encoded) if "polyline" in p]
        parts = [part for parts in lines_of(plain) for part in parts]
        assert len(polylines) == len(parts)
        for packet, part in zip(polylines, parts):
            degrees = packet["polyline"]["positions"]["cartographicDegrees"]
            assert len(degrees) == 3 * len(part)
            for k, want in enumerate(part):
                same_lon_lat(degrees[3 * k : 3 * k + 2], want, "polyline")


def rings_of(feature):
    geometry = feature["geometry"]
    if geometry["type"] == "Polygon":
        return [geometry["coordinates"][0]]
    return [polygon[0] for polygon in geometry["coordinates"]]


def check_footprint(base):
    # 03:00 is a Polygon; at 00:23 the ISS is near ±180° and its area a MultiPolygon.
    kinds = set()
    for time in ("2023-07-05T03:00:00Z", "2023-07-05T00:23:00Z"):
        body = {"tle": ISS, "time": time, "min_elevation_deg": 5}
        plain, encoded = answers(base, "/v1/footprint", body, "kml", KML)
        kinds.add(plain["geometry"]["type"])
        rings = rings_of(plain)
        placemark = list(parse_kml(encoded).features)[0]
        assert placemark.times.timestamp.dt == instant(plain["properties"]["time"])
        geometry = placemark.geometry
        polygons = [geometry] if type(geometry).__name__ == "Polygon" else list(geometry.geoms)
        assert len(polygons) == len(rings), (time, len(polygons), len(rings))
        for polygon, ring in zip(polygons, rings):
            coords = list(polygon.exterior.coords)
            assert len(coords) == len(ring)
            for got, want in zip(coords, ring):
                same_lon_lat(got, want, "ring")

        plain, encoded = answers(base, "/v1/footprint", body, "czml", "application/vnd.cesium.czml+json")
        polygons = [p for p in parse_czml(encoded) if "polygon" in p]
        assert len(polygons) == len(rings)
        for packet, ring in zip(polygons, rings_of(plain)):
            degrees = packet["polygon"]["positions"]["cartographicDegrees"]
            for k, want in enumerate(ring):
                same_lon_lat(degrees[3 * k : 3 * k + 2], want, "polygon")
    assert kinds == {"Polygon", "MultiPolygon"}, kinds


def check_positions(base):
    catalog = (ROOT / "tests/fixtures/catalog/active-2023-07-04.txt").read_text().splitlines()
    body = {"tle": "\n".join(catalog[: 3 * 300]), "time": "2023-07-05T00:00:00Z"}
    plain, encoded = answers(base, "/v1/positions", body, "kml", KML)
    document = parse_kml(encoded)
    assert data(document)["count"] == str(plain["count"])
    placemarks = list(document.features)
    assert len(placemarks) == len(plain["features"]) == plain["count"]
    for placemark, feature in zip(placemarks, plain["features"]):
        properties = feature["properties"]
        assert placemark.name == (properties["name"] or f"NORAD {properties['norad_id']}"), placemark.name
        assert data(placemark)["norad_id"] == str(properties["norad_id"])
        assert placemark.kml_geometry.altitude_mode.value == "absolute"
        x, y, z = placemark.geometry.coords[0]
        same_lon_lat((x, y), feature["geometry"]["coordinates"], properties["name"])
        close(z, properties["alt_km"] * 1e3, MM, f"{properties['name']} height")


def main():
    base = sys.argv[1].rstrip("/")
    for check in (check_ephemeris, check_ground_track, check_footprint, check_positions):
        check(base)
        print(f"{check.__name__}: ok")
    print(f"KML and CZML read back by fastkml and czml3: {checked} values agree with the JSON answers")


if __name__ == "__main__":
    main()
