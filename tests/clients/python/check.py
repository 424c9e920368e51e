"""Calls every operation of a running satrack through the client that
openapi-python-client generates from its OpenAPI document, and reads typed
fields of each answer: what a program written against the document would do.

Usage: python check.py BASE_URL (with the generated `satrack_client` importable).
Type-checked with `mypy --strict`; it has no casts and no Any.
"""

import datetime
import sys
from typing import TypeVar

from satrack_client import Client
from satrack_client.api.attitude import compute_attitude
from satrack_client.api.elements import compute_elements
from satrack_client.api.geometry import compute_footprint, compute_ground_track, compute_orbit
from satrack_client.api.propagation import (
    compute_catalog_passes,
    compute_eclipses,
    compute_ephemeris,
    compute_passes,
    compute_positions,
)
from satrack_client.api.service import get_health, get_metrics, get_openapi
from satrack_client.api.sky import compute_sky, compute_terminator
from satrack_client.models import (
    AttitudeRequest,
    AttitudeResponse,
    CatalogPassesRequest,
    CatalogPassesResponse,
    EclipsesRequest,
    EclipsesResponse,
    ElementsRequest,
    ElementsResponse,
    EphemerisRequest,
    EphemerisResponse,
    Footprint,
    FootprintRequest,
    GetOpenapiResponse200,
    GroundTrack,
    GroundTrackRequest,
    Health,
    Location,
    MultiPolygon,
    Observer,
    Omm,
    OrbitRequest,
    OrbitResponse,
    PassesRequest,
    PassesResponse,
    Polygon,
    PositionsRequest,
    PositionsResponse,
    Problem,
    SkyRequest,
    SkyResponse,
    Terminator,
    TerminatorRequest,
    TrackFeature,
    TrackPointFeature,
    Viewpoint,
)

ISS = (
    "ISS (ZARYA)\n"
    "1 25544U 98067A   23186.10968024 -.00120065  00000+0 -21640-2 0  9990\n"
    "2 25544  51.6388 239.6867 0000584  94.6274 310.4783 15.49533251404577"
)
MERIDIAN = (
    "MERIDIAN 7\n"
    "1 40296U 14069A   23185.47041009 -.00000155  00000+0  00000+0 0  9995\n"
    "2 40296  63.6127 339.5984 7126346 273.6989  14.7283  2.00604662 63585"
)
PORTO_ALEGRE = Observer(lat_deg=-30.0346, lon_deg=-51.2177, alt_m=10.0)
# Where ephemerides and the sky are seen from: a viewpoint, with no horizon.
PORTO_ALEGRE_VIEW = Viewpoint(lat_deg=-30.0346, lon_deg=-51.2177, alt_m=10.0)
UTC = datetime.timezone.utc
START = datetime.datetime(2023, 7, 5, 0, 0, tzinfo=UTC)

T = TypeVar("T")


def answer(value: T | Problem | str | None, kind: type[T], operation: str) -> T:
    """The answer as the type the document gives its 200, or exit saying what came."""
    if isinstance(value, kind):
        return value
    if isinstance(value, Problem):
        sys.exit(f"{operation}: {value.status} {value.title}: {value.detail}")
    sys.exit(f"{operation}: expected a {kind.__name__}, got {value!r}")


def check(condition: bool, what: str) -> None:
    if not condition:
        sys.exit(f"check failed: {what}")


def lon_lat(position: list[float], what: str) -> None:
    check(len(position) == 2, f"{what}: a position is [lon, lat]")
    lon, lat = position
    check(-180.0 <= lon <= 180.0 and -90.0 <= lat <= 90.0, f"{what}: {position} is not a lon/lat")


def rings(geometry: Polygon | MultiPolygon | None) -> list[list[list[float]]]:
    """The rings of an area, whichever geometry it has."""
    if isinstance(geometry, Polygon):
        return geometry.coordinates
    if isinstance(geometry, MultiPolygon):
        return [ring for polygon in geometry.coordinates for ring in polygon]
    return []


def main(base_url: str) -> None:
    client = Client(base_url=base_url, raise_on_unexpected_status=True)

    health = answer(get_health.sync(client=client), Health, "get_health")
    check(health.status == "ok", "health")
    metrics = answer(get_metrics.sync(client=client), str, "get_metrics")
    check("satrack_http_requests_total" in metrics, "metrics")
    document = answer(get_openapi.sync(client=client), GetOpenapiResponse200, "get_openapi")
    check("paths" in document.additional_properties, "the document has paths")

    elements = answer(
        compute_elements.sync(client=client, body=ElementsRequest(tle=ISS)), ElementsResponse, "compute_elements"
    )
    check(elements.norad_id == 25544, "norad_id")
    check(elements.epoch.year == 2023 and elements.epoch.tzinfo is not None, "epoch is an aware datetime")
    omm = Omm(
        object_name="ISS (ZARYA)",
        epoch="2008-09-20T12:25:40.104192",
        mean_motion=15.72125391,
        eccentricity=0.0006703,
        inclination=51.6416,
        ra_of_asc_node=247.4627,
        arg_of_pericenter=130.536,
        mean_anomaly=325.0288,
        norad_cat_id=25544,
        bstar=-1.1606e-5,
    )
    from_omm = answer(
        compute_elements.sync(client=client, body=ElementsRequest(omm=omm)), ElementsResponse, "compute_elements"
    )
    check(from_omm.epoch.year == 2008 and abs(from_omm.inclination_deg - 51.6416) < 1e-9, "elements from OMM")

    orbit = answer(
        compute_orbit.sync(client=client, body=OrbitRequest(tle=ISS, points=64)), OrbitResponse, "compute_orbit"
    )
    check(len(orbit.path_km) == 64 and all(len(p) == 3 for p in orbit.path_km), "orbit path")
    check(orbit.time.tzinfo is not None, "orbit time")

    ephemeris = answer(
        compute_ephemeris.sync(
            client=client,
            body=EphemerisRequest(
                tle=ISS, start=START, stop=START + datetime.timedelta(minutes=10), step_s=60.0, observer=PORTO_ALEGRE_VIEW
            ),
        ),
        EphemerisResponse,
        "compute_ephemeris",
    )
    check(len(ephemeris.points) == 11, "ephemeris samples")
    first = ephemeris.points[0]
    check(first.time == START, f"first sample at {first.time}")
    check(isinstance(first.elevation_deg, float), "look angles with an observer")

    track = answer(
        compute_ground_track.sync(
            client=client,
            body=GroundTrackRequest(tle=ISS, start=START, duration_s=5400.0, step_s=60.0, points=True),
        ),
        GroundTrack,
        "compute_ground_track",
    )
    lines = [f for f in track.features if isinstance(f, TrackFeature)]
    samples = [f for f in track.features if isinstance(f, TrackPointFeature)]
    check(len(lines) == 1 and len(samples) == 91, f"{len(lines)} track and {len(samples)} sample features")
    line = lines[0]
    check(line.properties.start == START and line.properties.norad_id == 25544, "track properties")
    for part in line.geometry.coordinates:
        check(len(part) >= 2, "each line of the track has two positions or more")
        for position in part:
            lon_lat(position, "track")
    check(samples[0].properties.time == START, "first sample time")
    lon_lat(samples[0].geometry.coordinates, "sample")

    footprint = answer(
        compute_footprint.sync(
            client=client, body=FootprintRequest(tle=ISS, time=START, min_elevation_deg=10.0)
        ),
        Footprint,
        "compute_footprint",
    )
    ring = rings(footprint.geometry)[0]
    check(len(ring) >= 4 and ring[0] == ring[-1], "the footprint ring is closed")
    for position in ring:
        lon_lat(position, "footprint")
    check(footprint.properties.time == START and footprint.properties.ground_radius_km > 0, "footprint properties")

    attitude = answer(
        compute_attitude.sync(
            client=client,
            body=AttitudeRequest(tle=ISS, time=START, target=Location(lat_deg=0.0, lon_deg=0.0)),
        ),
        AttitudeResponse,
        "compute_attitude",
    )
    check(attitude.time == START and isinstance(attitude.visible, bool), "attitude")

    passes = answer(
        compute_passes.sync(
            client=client,
            body=PassesRequest(tle=ISS, start=START, duration_s=86400.0, observer=PORTO_ALEGRE, min_elevation_deg=10.0),
        ),
        PassesResponse,
        "compute_passes",
    )
    check(len(passes.passes) > 0, "some passes in a day")
    for one in passes.passes:
        check(START <= one.aos < one.tca < one.los, f"pass times in order: {one.aos} {one.tca} {one.los}")
        check(abs((one.los - one.aos).total_seconds() - one.duration_s) < 1e-3, "duration is los - aos")

    eclipses = answer(
        compute_eclipses.sync(client=client, body=EclipsesRequest(tle=ISS, start=START, duration_s=86400.0)),
        EclipsesResponse,
        "compute_eclipses",
    )
    check(eclipses.start == START and len(eclipses.eclipses) > 0, "eclipses in a day")
    for eclipse in eclipses.eclipses:
        entry, exit_ = eclipse.umbra_entry, eclipse.umbra_exit
        if isinstance(entry, datetime.datetime) and isinstance(exit_, datetime.datetime):
            check(entry < exit_, "umbra entry before exit")

    positions = answer(
        compute_positions.sync(
            client=client, body=PositionsRequest(tle=ISS + "\n" + MERIDIAN, time=START, observer=PORTO_ALEGRE)
        ),
        PositionsResponse,
        "compute_positions",
    )
    check(positions.count == len(positions.features) == 2 and positions.errors == [], "positions' count")
    check(positions.time == START, "positions' time")
    for feature in positions.features:
        lon_lat(feature.geometry.coordinates, "position")
        check(isinstance(feature.properties.elevation_deg, float), "look angles with an observer")
    check({f.properties.norad_id for f in positions.features} == {25544, 40296}, "both satellites")

    catalog_passes = answer(
        compute_catalog_passes.sync(
            client=client,
            body=CatalogPassesRequest(tle=ISS + "\n" + MERIDIAN, start=START, observer=PORTO_ALEGRE),
        ),
        CatalogPassesResponse,
        "compute_catalog_passes",
    )
    check(len(catalog_passes.passes) > 0, "catalog passes")
    check(all(p.aos <= p.los for p in catalog_passes.passes), "catalog pass times")

    sky = answer(
        compute_sky.sync(client=client, body=SkyRequest(time=START, observer=PORTO_ALEGRE_VIEW)), SkyResponse, "compute_sky"
    )
    check(sky.time == START and -90.0 <= sky.sun.subpoint.lat_deg <= 90.0, "the Sun's subpoint")
    check(isinstance(sky.moon.elevation_deg, float), "the Moon's elevation")

    night = answer(
        compute_terminator.sync(client=client, body=TerminatorRequest(time=START, twilight=True)),
        Terminator,
        "compute_terminator",
    )
    check(len(night.features) == 4 and night.time == START, "the night side and three twilight bands")
    check([f.properties.sun_elevation_below_deg for f in night.features] == [0.0, -6.0, -12.0, -18.0], "depths")
    ring = rings(night.features[0].geometry)[0]
    check(ring[0] == ring[-1], "the night ring is closed")

    print("python client: every operation answered with the types the document gives")


if __name__ == "__main__":
    main(sys.argv[1])
