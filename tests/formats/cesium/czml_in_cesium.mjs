// satrack's CZML answers loaded by CesiumJS (its CzmlDataSource, no globe:
// nothing here needs WebGL) in headless Chromium, and the positions CesiumJS
// computes from them compared with the JSON answers to the same requests.
//
//   node czml_in_cesium.mjs http://127.0.0.1:8080
//   CHROMIUM     the browser binary (default /usr/bin/chromium)
//
// Prints one line per check and "N passed, M failed"; exits 1 when any failed.

import { chromium } from 'playwright-core';
import { createRequire } from 'node:module';
import path from 'node:path';

const BASE = (process.argv[2] || 'http://127.0.0.1:18181').replace(/\/+$/, '');
const CHROMIUM = process.env.CHROMIUM || '/usr/bin/chromium';
const require = createRequire(import.meta.url);
const CESIUM = path.join(path.dirname(require.resolve('cesium/package.json')), 'Build', 'Cesium', 'Cesium.js');

const browser = await chromium.launch({ executablePath: CHROMIUM, args: ['--no-sandbox'] });
const page = await browser.newPage();
const errors = [];
page.on('pageerror', (error) => errors.push(error.message));
// The page is served by satrack, so that the answers are fetched from its own origin.
await page.goto(`${BASE}/healthz`);
await page.addScriptTag({ path: CESIUM });

const results = await page.evaluate(async () => {
  const ISS = 'ISS (ZARYA)\n1 25544U 98067A   23186.10968024 -.00120065  00000+0 -21640-2 0  9990\n'
    + '2 25544  51.6388 239.6867 0000584  94.6274 310.4783 15.49533251404577';
  const post = async (route, body) => {
    const reply = await fetch(route, { method: 'POST', headers: { 'content-type': 'application/json' }, body: JSON.stringify(body) });
    if (!reply.ok) throw new Error(`${route}: ${reply.status} ${await reply.text()}`);
    return reply.json();
  };
  const checks = [];
  const check = (name, ok, info) => checks.push({ name, ok, info });
  const degrees = (cartesian) => {
    const c = Cesium.Ellipsoid.WGS84.cartesianToCartographic(cartesian);
    return [Cesium.Math.toDegrees(c.longitude), Cesium.Math.toDegrees(c.latitude)];
  };
  // Half the printed 1e-7 degree, and what the round trip through Cartesian3 adds.
  const sameLonLat = (got, want) => Math.abs(got[0] - want[0]) <= 0.5e-7 + 1e-9 && Math.abs(got[1] - want[1]) <= 0.5e-7 + 1e-9;

  // The ephemeris: every minute in CZML, every half minute in JSON.
  const body = { tle: ISS, start: '2023-07-05T00:00:00Z', stop: '2023-07-05T01:30:00Z', step_s: 60 };
  const czml = await post('/v1/ephemeris', { ...body, format: 'czml' });
  const json = await post('/v1/ephemeris', { ...body, step_s: 30 });
  const source = await Cesium.CzmlDataSource.load(czml);
  const satellite = source.entities.getById('satellite/25544');
  check('the satellite is an entity named as the JSON answer', satellite && satellite.name === json.name, satellite && satellite.name);
  check('its position is Earth-fixed', satellite.position.referenceFrame === Cesium.ReferenceFrame.FIXED);
  const first = Cesium.JulianDate.fromIso8601(json.points[0].time);
  const last = Cesium.JulianDate.fromIso8601(json.points[json.points.length - 1].time);
  check('it is available from the first sample to the last',
    Cesium.JulianDate.equals(satellite.availability.start, first) && Cesium.JulianDate.equals(satellite.availability.stop, last));
  check('the clock starts at the first sample', Cesium.JulianDate.equals(source.clock.startTime, first));
  let atSamples = 0;
  let between = 0;
  json.points.forEach((point, i) => {
    const got = satellite.position.getValue(Cesium.JulianDate.fromIso8601(point.time));
    const want = new Cesium.Cartesian3(...point.position_ecef_km.map((km) => km * 1000));
    const miss = Cesium.Cartesian3.distance(got, want);
    if (i % 2 === 0) atSamples = Math.max(atSamples, miss); else between = Math.max(between, miss);
  });
  // Each axis is printed to the millimetre: at most √3 / 2 mm off in all.
  check('at the samples CesiumJS puts it where the JSON does, to 1 mm', atSamples <= 0.87e-3, `${atSamples.toExponential(2)} m`);
  check('between them its Lagrange interpolation stays within 5 cm', between <= 0.05, `${between.toExponential(2)} m`);

  // The ground track: a polyline per part of the GeoJSON MultiLineString.
  const track = { tle: ISS, start: '2023-07-05T00:00:00Z', duration_s: 10800, step_s: 60 };
  const geojson = await post('/v1/ground-track', track);
  const parts = geojson.features[0].geometry.coordinates;
  const lines = (await Cesium.CzmlDataSource.load(await post('/v1/ground-track', { ...track, format: 'czml' })))
    .entities.values.filter((entity) => entity.polyline);
  check('the ground track is a polyline per part, cut at ±180° as the GeoJSON is', lines.length === parts.length && parts.length >= 2,
    `${lines.length} polylines, ${parts.length} parts`);
  const now = Cesium.JulianDate.now();
  const trackOk = lines.every((line, k) => {
    const positions = line.polyline.positions.getValue(now);
    return positions.length === parts[k].length && positions.every((p, i) => sameLonLat(degrees(p), parts[k][i]));
  });
  check('its positions are the GeoJSON coordinates, to 1e-7°', trackOk);
  check('it is clamped to the ground', lines.every((line) => line.polyline.clampToGround.getValue(now) === true));

  // The footprint, cut at ±180°: a polygon per ring.
  const area = { tle: ISS, time: '2023-07-05T00:23:00Z', min_elevation_deg: 5 };
  const feature = await post('/v1/footprint', area);
  const rings = feature.geometry.type === 'Polygon' ? [feature.geometry.coordinates[0]] : feature.geometry.coordinates.map((p) => p[0]);
  const polygons = (await Cesium.CzmlDataSource.load(await post('/v1/footprint', { ...area, format: 'czml' })))
    .entities.values.filter((entity) => entity.polygon);
  check('the footprint is a polygon per GeoJSON ring', polygons.length === rings.length && rings.length === 2,
    `${polygons.length} polygons, ${rings.length} rings`);
  const ringsOk = polygons.every((polygon, k) => {
    const positions = polygon.polygon.hierarchy.getValue(now).positions;
    return positions.length === rings[k].length && positions.every((p, i) => sameLonLat(degrees(p), rings[k][i]));
  });
  check('its vertices are the GeoJSON ring\'s, to 1e-7°', ringsOk);
  check('its edges are rhumb lines, straight in longitude and latitude as GeoJSON\'s',
    polygons.every((polygon) => polygon.polygon.arcType.getValue(now) === Cesium.ArcType.RHUMB));
  return checks;
});

let passed = 0;
let failed = 0;
for (const { name, ok, info } of results) {
  if (ok) passed++; else failed++;
  console.log(`${ok ? 'PASS' : 'FAIL'} ${name}${info ? ` (${info})` : ''}`);
}
for (const error of errors) {
  failed++;
  console.log(`FAIL page error: ${error}`);
}
await browser.close();
console.log(`${passed} passed, ${failed} failed`);
process.exit(failed === 0 ? 0 : 1);
