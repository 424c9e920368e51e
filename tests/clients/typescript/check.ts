// Calls every operation of a running satrack through openapi-fetch, typed by
// the `paths` openapi-typescript generates from the OpenAPI document, and reads
// typed fields of each answer: what a program written against the document
// would do. Usage: node out/check.js BASE_URL. Compiled with tsc --strict; it
// has no casts (`as`), no `any` and no non-null assertions.

import createClient from "openapi-fetch";
import type { components, paths } from "./generated/satrack.js";

type Schemas = components["schemas"];
type Position = number[];

const ISS =
  "ISS (ZARYA)\n" +
  "1 25544U 98067A   23186.10968024 -.00120065  00000+0 -21640-2 0  9990\n" +
  "2 25544  51.6388 239.6867 0000584  94.6274 310.4783 15.49533251404577";
const MERIDIAN =
  "MERIDIAN 7\n" +
  "1 40296U 14069A   23185.47041009 -.00000155  00000+0  00000+0 0  9995\n" +
  "2 40296  63.6127 339.5984 7126346 273.6989  14.7283  2.00604662 63585";
const PORTO_ALEGRE: Schemas["Observer"] = { lat_deg: -30.0346, lon_deg: -51.2177, alt_m: 10 };
const START = "2023-07-05T00:00:00Z";

function check(condition: boolean, what: string): void {
  if (!condition) {
    throw new Error(`check failed: ${what}`);
  }
}

/** The answer of a call, or an error naming the operation and the problem. */
function answer<T>(operation: string, result: { data?: T; error?: unknown; response: Response }): T {
  if (result.data === undefined) {
    throw new Error(`${operation}: ${result.response.status} ${JSON.stringify(result.error)}`);
  }
  return result.data;
}

/** An RFC 3339 time as milliseconds since 1970, checked to parse. */
function instant(text: string, what: string): number {
  const ms = Date.parse(text);
  check(!Number.isNaN(ms), `${what}: ${text} is not a date-time`);
  return ms;
}

function lonLat(position: Position, what: string): void {
  const [lon, lat] = position;
  check(position.length === 2 && lon !== undefined && lat !== undefined, `${what}: a position is [lon, lat]`);
  check(Math.abs(lon ?? NaN) <= 180 && Math.abs(lat ?? NaN) <= 90, `${what}: ${position} is not a lon/lat`);
}

/** The rings of an area, whichever geometry it has. */
function rings(geometry: Schemas["Area"] | null): Position[][] {
  if (geometry === null) {
    return [];
  }
  if (geometry.type === "Polygon") {
    return geometry.coordinates;
  }
  return geometry.coordinates.flat();
}

function isTrack(feature: Schemas["GroundTrackFeature"]): feature is Schemas["TrackFeature"] {
  return feature.geometry.type === "MultiLineString";
}

function isSample(feature: Schemas["GroundTrackFeature"]): feature is Schemas["TrackPointFeature"] {
  return feature.geometry.type === "Point";
}

async function main(baseUrl: string): Promise<void> {
  // The answers this program reads are the JSON and GeoJSON ones: with the
  // media types named, openapi-fetch types each answer by its JSON schema
  // alone rather than as a union with the CSV, KML or CZML the same operation
  // can give with another `format`. The metrics are text.
  const client = createClient<paths, "application/json" | "application/geo+json">({ baseUrl });
  const text = createClient<paths, "text/plain">({ baseUrl });

  const health = answer("get_health", await client.GET("/healthz"));
  check(health.status === "ok", "health");
  const metrics = answer("get_metrics", await text.GET("/metrics", { parseAs: "text" }));
  check(metrics.includes("satrack_http_requests_total"), "metrics");
  const document = answer("get_openapi", await client.GET("/openapi.json"));
  check("paths" in document, "the document has paths");

  const elements = answer("compute_elements", await client.POST("/v1/elements", { body: { tle: ISS } }));
  check(elements.norad_id === 25544, "norad_id");
  check(new Date(instant(elements.epoch, "epoch")).getUTCFullYear() === 2023, "epoch");
  const omm: Schemas["Omm"] = {
    OBJECT_NAME: "ISS (ZARYA)",
    EPOCH: "2008-09-20T12:25:40.104192",
    MEAN_MOTION: 15.72125391,
    ECCENTRICITY: 0.0006703,
    INCLINATION: 51.6416,
    RA_OF_ASC_NODE: 247.4627,
    ARG_OF_PERICENTER: 130.536,
    MEAN_ANOMALY: 325.0288,
    NORAD_CAT_ID: 25544,
    BSTAR: -1.1606e-5,
  };
  const fromOmm = answer("compute_elements", await client.POST("/v1/elements", { body: { omm } }));
  check(Math.abs(fromOmm.inclination_deg - 51.6416) < 1e-9, "elements from OMM");

  const orbit = answer("compute_orbit", await client.POST("/v1/orbit", { body: { tle: ISS, points: 64 } }));
  check(orbit.path_km.length === 64 && orbit.path_km.every((p) => p.length === 3), "orbit path");
  instant(orbit.time, "orbit time");

  const ephemeris = answer(
    "compute_ephemeris",
    await client.POST("/v1/ephemeris", {
      body: { tle: ISS, start: START, stop: "2023-07-05T00:10:00Z", step_s: 60, observer: PORTO_ALEGRE },
    }),
  );
  check(ephemeris.points.length === 11, "ephemeris samples");
  const first = ephemeris.points[0];
  check(first !== undefined && instant(first.time, "sample") === Date.parse(START), "first sample time");
  check(typeof first?.elevation_deg === "number", "look angles with an observer");

  const track = answer(
    "compute_ground_track",
    await client.POST("/v1/ground-track", {
      body: { tle: ISS, start: START, duration_s: 5400, step_s: 60, points: true },
    }),
  );
  const lines = track.features.filter(isTrack);
  const samples = track.features.filter(isSample);
  check(lines.length === 1 && samples.length === 91, `${lines.length} track and ${samples.length} sample features`);
  for (const line of lines) {
    check(instant(line.properties.start, "track start") === Date.parse(START), "track start");
    check(line.properties.norad_id === 25544, "track norad_id");
    for (const part of line.geometry.coordinates) {
      check(part.length >= 2, "each line of the track has two positions or more");
      part.forEach((position) => lonLat(position, "track"));
    }
  }
  for (const sample of samples) {
    instant(sample.properties.time, "sample time");
    lonLat(sample.geometry.coordinates, "sample");
  }

  const footprint = answer(
    "compute_footprint",
    await client.POST("/v1/footprint", { body: { tle: ISS, time: START, min_elevation_deg: 10 } }),
  );
  const ring = rings(footprint.geometry)[0] ?? [];
  check(ring.length >= 4 && JSON.stringify(ring[0]) === JSON.stringify(ring[ring.length - 1]), "closed ring");
  ring.forEach((position) => lonLat(position, "footprint"));
  check(footprint.properties.ground_radius_km > 0, "footprint radius");

  const attitude = answer(
    "compute_attitude",
    await client.POST("/v1/attitude", { body: { tle: ISS, time: START, target: { lat_deg: 0, lon_deg: 0 } } }),
  );
  check(typeof attitude.visible === "boolean", "attitude");
  instant(attitude.time, "attitude time");

  const passes = answer(
    "compute_passes",
    await client.POST("/v1/passes", {
      body: { tle: ISS, start: START, duration_s: 86400, observer: PORTO_ALEGRE, min_elevation_deg: 10 },
    }),
  );
  check(passes.passes.length > 0, "some passes in a day");
  for (const pass of passes.passes) {
    const [aos, tca, los] = [instant(pass.aos, "aos"), instant(pass.tca, "tca"), instant(pass.los, "los")];
    check(Date.parse(START) <= aos && aos < tca && tca < los, `pass times in order: ${pass.aos} ${pass.los}`);
    check(Math.abs((los - aos) / 1000 - pass.duration_s) < 1e-3, "duration is los - aos");
  }

  const eclipses = answer(
    "compute_eclipses",
    await client.POST("/v1/eclipses", { body: { tle: ISS, start: START, duration_s: 86400 } }),
  );
  check(eclipses.eclipses.length > 0, "eclipses in a day");
  for (const eclipse of eclipses.eclipses) {
    if (typeof eclipse.umbra_entry === "string" && typeof eclipse.umbra_exit === "string") {
      check(instant(eclipse.umbra_entry, "umbra entry") < instant(eclipse.umbra_exit, "umbra exit"), "umbra");
    }
  }

  const positions = answer(
    "compute_positions",
    await client.POST("/v1/positions", { body: { tle: `${ISS}\n${MERIDIAN}`, time: START, observer: PORTO_ALEGRE } }),
  );
  check(positions.count === positions.features.length && positions.count === 2, "positions' count");
  check(positions.errors.length === 0 && instant(positions.time, "time") === Date.parse(START), "positions");
  for (const feature of positions.features) {
    lonLat(feature.geometry.coordinates, "position");
    check(typeof feature.properties.elevation_deg === "number", "look angles with an observer");
  }
  const ids = positions.features.map((f) => f.properties.norad_id).sort((a, b) => a - b);
  check(JSON.stringify(ids) === "[25544,40296]", "both satellites");

  const catalogPasses = answer(
    "compute_catalog_passes",
    await client.POST("/v1/catalog-passes", {
      body: { tle: `${ISS}\n${MERIDIAN}`, start: START, observer: PORTO_ALEGRE },
    }),
  );
  check(catalogPasses.passes.length > 0, "catalog passes");
  for (const pass of catalogPasses.passes) {
    check(instant(pass.aos, "aos") <= instant(pass.los, "los"), "catalog pass times");
  }

  const sky = answer("compute_sky", await client.POST("/v1/sky", { body: { time: START, observer: PORTO_ALEGRE } }));
  check(Math.abs(sky.sun.subpoint.lat_deg) <= 90, "the Sun's subpoint");
  instant(sky.time, "sky time");

  const night = answer(
    "compute_terminator",
    await client.POST("/v1/terminator", { body: { time: START, twilight: true } }),
  );
  const depths = night.features.map((f) => f.properties.sun_elevation_below_deg);
  check(JSON.stringify(depths) === "[0,-6,-12,-18]", `depths ${depths}`);
  const nightRing = rings(night.features[0]?.geometry ?? null)[0] ?? [];
  check(JSON.stringify(nightRing[0]) === JSON.stringify(nightRing[nightRing.length - 1]), "closed night ring");

  console.log("typescript client: every operation answered with the types the document gives");
}

const baseUrl = process.argv[2];
if (baseUrl === undefined) {
  throw new Error("usage: node out/check.js BASE_URL");
}
await main(baseUrl);
