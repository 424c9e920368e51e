// End-to-end test of the satrack map page in headless Chromium.
//
//   SATRACK_URL  base URL of a running satrack (default http://127.0.0.1:18181)
//   CHROMIUM     the browser binary (default /usr/bin/chromium)
//
// Prints one line per check and ends with "N passed, M failed"; exits 1 when
// any check failed. Screenshots go to tests/artifacts/.

import { chromium } from 'playwright-core';
import { mkdirSync } from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const BASE = (process.env.SATRACK_URL || 'http://127.0.0.1:18181').replace(/\/+$/, '');
const CHROMIUM = process.env.CHROMIUM || '/usr/bin/chromium';
const ORIGIN = new URL(BASE).origin;
const HERE = path.dirname(fileURLToPath(import.meta.url));
const ARTIFACTS = path.resolve(HERE, '..', 'artifacts');
const WAIT = 20000;

const ISS = [
  'ISS (ZARYA)',
  '1 25544U 98067A   23186.10968024 -.00120065  00000+0 -21640-2 0  9990',
  '2 25544  51.6388 239.6867 0000584  94.6274 310.4783 15.49533251404577',
].join('\n');
const MERIDIAN = [
  'MERIDIAN 7',
  '1 40296U 14069A   23185.47041009 -.00000155  00000+0  00000+0 0  9995',
  '2 40296  63.6127 339.5984 7126346 273.6989  14.7283  2.00604662 63585',
].join('\n');
// the ISS set with the last checksum digit of line 2 changed (7 -> 8)
const ISS_BAD = ISS.slice(0, -1) + '8';
const CATALOG = [ISS, MERIDIAN, ISS_BAD.replace('ISS (ZARYA)', 'BROKEN CHECKSUM')].join('\n');
// Iridium 33 and Cosmos 2251, the last sets before their collision on
// 2009-02-10 at 16:55:59.8 UTC, 0.698 km apart (tests/fixtures/conjunctions).
const IRIDIUM_33 = [
  'IRIDIUM 33',
  '1 24946U 97051C   09040.78448243  .00000153  00000-0  47668-4 0  9994',
  '2 24946  86.3994 121.7028 0002288  85.1644 274.9812 14.34219863597336',
].join('\n');
const COSMOS_2251 = [
  'COSMOS 2251',
  '1 22675U 93036A   09040.49834364 -.00000001  00000-0  95251-5 0  9996',
  '2 22675  74.0355  19.4646 0016027  98.7014 261.5952 14.31135643817415',
].join('\n');

let passed = 0;
let failed = 0;

// Console errors, page errors and off-origin requests, each with the check it happened in.
const incidents = [];
let currentCheck = '(setup)';
// While set, a predicate for console errors a check expects (the browser logs
// every 4xx answer, e.g. the API's 422 for a malformed element set).
let expectedConsole = null;

function report(ok, name, info) {
  if (ok) passed++; else failed++;
  console.log(`${ok ? 'PASS' : 'FAIL'} ${name}${info ? ` (${info})` : ''}`);
}

async function check(name, fn) {
  currentCheck = name;
  const before = incidents.length;
  let info = '';
  let error = null;
  try {
    info = (await fn()) || '';
  } catch (err) {
    error = err;
  } finally {
    expectedConsole = null;
  }
  const fresh = incidents.slice(before);
  if (error) report(false, name, String(error && error.message ? error.message : error).split('\n')[0]);
  else if (fresh.length) report(false, name, `${fresh.length} incident(s): ${fresh.map((i) => i.text).join(' | ')}`);
  else report(true, name, info);
}

function assert(cond, message) {
  if (!cond) throw new Error(message);
}

function isLocalScheme(url) {
  return /^(data|blob|about):/i.test(url);
}

async function trackDs(page) {
  return page.$$eval('path.track', (ps) => ps.map((p) => p.getAttribute('d')).join('|'));
}

// The longitude step from a to b, in [-180, 180).
function lonStep(a, b) {
  return (((b - a) % 360) + 540) % 360 - 180;
}

// The subsolar marker's position, the night regions' outlines, and for each
// region (0°, -6°, -12°, -18°) whether it holds the subsolar point (lit) and
// the antisolar point (dark), by the drawn fills.
async function sunAt(page) {
  return page.evaluate(() => {
    const e = document.getElementById('subsolar');
    const lat = Number(e.getAttribute('data-lat'));
    const lon = Number(e.getAttribute('data-lon'));
    const regions = [...document.querySelectorAll('#night path.night')];
    const anti = lon > 0 ? lon - 180 : lon + 180;
    return {
      lat,
      lon,
      night: regions.map((p) => p.getAttribute('d')).join('|'),
      lit: regions.map((p) => p.isPointInFill(new DOMPoint(lon, -lat))),
      dark: regions.map((p) => p.isPointInFill(new DOMPoint(anti, lat))),
    };
  });
}

async function drawTle(page, tle) {
  await page.fill('#tle', tle);
  await page.click('#draw');
}

async function waitDrawn(page, namePart) {
  await page.waitForFunction(
    (name) => {
      const s = document.getElementById('status').textContent || '';
      return !document.getElementById('draw').disabled && s.includes(name) && document.querySelectorAll('path.track').length > 0;
    },
    namePart,
    { timeout: WAIT },
  );
}

async function main() {
  mkdirSync(ARTIFACTS, { recursive: true });
  console.log(`satrack page test: ${BASE} with ${CHROMIUM}`);

  let browser;
  try {
    browser = await chromium.launch({
      executablePath: CHROMIUM,
      args: [
        '--headless=new', '--no-sandbox', '--disable-gpu', '--disable-background-networking',
        '--disable-component-update', '--disable-sync', '--no-first-run', '--disable-quic',
      ],
    });
  } catch (err) {
    report(false, 'launch Chromium', String(err.message).split('\n')[0]);
    return;
  }

  try {
    // A browser context that lets no request leave the origin, and says so.
    const newContext = async (options) => {
      const ctx = await browser.newContext({ viewport: { width: 1280, height: 800 }, deviceScaleFactor: 1, ...options });
      await ctx.route('**/*', (route) => {
        const url = route.request().url();
        if (isLocalScheme(url) || new URL(url).origin === ORIGIN) return route.continue();
        incidents.push({ check: currentCheck, text: `off-origin request ${url}` });
        return route.abort('blockedbyclient');
      });
      ctx.on('request', (req) => {
        const url = req.url();
        if (!isLocalScheme(url) && new URL(url).origin !== ORIGIN
          && !incidents.some((i) => i.text === `off-origin request ${url}`)) {
          incidents.push({ check: currentCheck, text: `off-origin request ${url}` });
        }
      });
      return ctx;
    };
    const context = await newContext({});
    const watch = (page) => {
      page.on('console', (msg) => {
        if (msg.type() !== 'error') return;
        const loc = msg.location() || {};
        if (expectedConsole && expectedConsole(msg.text(), loc.url || '')) return;
        incidents.push({ check: currentCheck, text: `console error: ${msg.text()}${loc.url ? ` at ${loc.url}` : ''}` });
      });
      page.on('pageerror', (err) => {
        incidents.push({ check: currentCheck, text: `page error: ${err.message}` });
      });
    };

    const page = await context.newPage();
    watch(page);

    await check('page loads', async () => {
      const res = await page.goto(`${BASE}/`, { waitUntil: 'load' });
      assert(res && res.status() === 200, `GET / answered ${res && res.status()}`);
      const title = await page.title();
      assert(/satrack/i.test(title), `title is "${title}"`);
      await page.waitForSelector('svg#map', { timeout: WAIT });
      return `title "${title}"`;
    });

    await check('preloaded example draws track, footprint, sub-satellite star and land', async () => {
      await page.waitForFunction(() => document.querySelectorAll('path.track').length > 0
        && document.querySelectorAll('path.footprint').length > 0
        && document.getElementById('subpoint').getAttribute('visibility') === 'visible'
        && document.querySelectorAll('#land path').length > 0
        && document.querySelectorAll('#graticule line').length > 0, null, { timeout: WAIT });
      const n = await page.evaluate(() => ({
        tracks: document.querySelectorAll('path.track').length,
        footprints: document.querySelectorAll('path.footprint').length,
        land: document.querySelectorAll('#land path').length,
        note: document.getElementById('time-note').textContent,
      }));
      const box = await page.locator('#subpoint').boundingBox();
      assert(box && box.width > 4, 'the sub-satellite star has no size on screen');
      await page.waitForTimeout(300);
      await page.screenshot({ path: path.join(ARTIFACTS, 'desktop-1280x800.png') });
      await page.screenshot({ path: path.join(ARTIFACTS, 'desktop-1280x800-full.png'), fullPage: true });
      return `${n.tracks} track parts, ${n.footprints} footprint polygon(s), ${n.land} land polygons; note: "${n.note}"`;
    });

    await check('night, twilight bands, Sun and Moon markers and the eclipsed track are drawn', async () => {
      await page.waitForFunction(() => document.querySelectorAll('#night path.night').length >= 4
        && document.getElementById('subsolar').getAttribute('visibility') === 'visible'
        && document.getElementById('sublunar').getAttribute('visibility') === 'visible', null, { timeout: WAIT });
      const bands = await page.$$eval('#night path.night', (ps) => ps.map((p) => p.getAttribute('data-below')));
      assert(bands.join(',') === '0,-6,-12,-18', `night regions drawn in the order ${bands.join(',')}`);
      const sun = await sunAt(page);
      assert(sun.lit.every((inside) => !inside), `the subsolar point is inside night region(s) ${sun.lit}`);
      assert(sun.dark.every((inside) => inside), `the antisolar point is outside night region(s) ${sun.dark}`);
      for (const id of ['#subsolar', '#sublunar']) {
        const box = await page.locator(id).boundingBox();
        assert(box && box.width > 6, `${id} has no size on screen`);
      }
      const track = await page.evaluate(() => {
        const dash = (sel) => [...document.querySelectorAll(sel)].map((p) => getComputedStyle(p).strokeDasharray);
        return { sunlit: dash('path.track-sunlit'), umbra: dash('path.track-umbra'), penumbra: dash('path.track-penumbra') };
      });
      assert(track.sunlit.length > 0 && track.umbra.length > 0, `track parts: ${track.sunlit.length} sunlit, ${track.umbra.length} in umbra`);
      assert(track.sunlit.every((d) => d === 'none'), `a sunlit part is dashed: ${track.sunlit}`);
      assert([...track.umbra, ...track.penumbra].every((d) => d !== 'none'), 'an eclipsed part is drawn solid');
      const legend = (await page.textContent('.legend')).replace(/\s+/g, ' ');
      for (const words of ['sunlit', 'penumbra', "Earth's shadow", 'night', 'twilight', 'Sun overhead', 'Moon overhead']) {
        assert(legend.includes(words), `no "${words}" in the legend: ${legend}`);
      }
      await page.screenshot({ path: path.join(ARTIFACTS, 'light-1280x800.png') });
      return `subsolar ${sun.lat.toFixed(2)}, ${sun.lon.toFixed(2)}; track parts: ${track.sunlit.length} sunlit, `
        + `${track.penumbra.length} penumbra, ${track.umbra.length} umbra`;
    });

    await check('night and the Sun move with the time slider, 15° of longitude an hour', async () => {
      const before = await sunAt(page);
      const moon0 = Number(await page.getAttribute('#sublunar', 'data-lon'));
      await page.fill('#slider', '3600');
      await page.dispatchEvent('#slider', 'input');
      await page.waitForFunction((lon) => document.getElementById('subsolar').getAttribute('data-lon') !== lon,
        String(before.lon), { timeout: WAIT });
      const after = await sunAt(page);
      const moved = lonStep(before.lon, after.lon);
      assert(Math.abs(moved + 15) < 0.02, `the subsolar point moved ${moved}° in longitude in 1 h`);
      assert(after.night !== before.night, 'the night regions did not change');
      assert(after.lit.every((inside) => !inside) && after.dark.every((inside) => inside),
        'the night regions are not centred on the new antisolar point');
      const moon = lonStep(moon0, Number(await page.getAttribute('#sublunar', 'data-lon')));
      assert(moon < -14 && moon > -15, `the Moon's subpoint moved ${moon}° in longitude in 1 h`);
      return `subsolar longitude ${before.lon.toFixed(3)} -> ${after.lon.toFixed(3)}, Moon ${moon.toFixed(2)}°`;
    });

    await check('a moving slider asks at most once per position, aborts stale requests, and the newest answer wins', async () => {
      const base = await sunAt(page); // at +1 h
      let asked = 0;
      let aborted = 0;
      const onRequest = (req) => { if (req.url().endsWith('/v1/terminator')) asked++; };
      const onFailed = (req) => { if (req.url().endsWith('/v1/terminator')) aborted++; };
      page.on('request', onRequest);
      page.on('requestfailed', onFailed);
      // the answer for +1 h 05 min comes late: it must not replace a newer one
      const slowTime = new Date(Date.parse(await page.evaluate(() => document.getElementById('shown-time').textContent
        .replace(' UTC', 'Z').replace(' ', 'T'))) + 300000).toISOString().slice(0, 19);
      await page.route('**/v1/terminator', async (route) => {
        if (JSON.parse(route.request().postData()).time.startsWith(slowTime)) await new Promise((r) => setTimeout(r, 1500));
        await route.continue().catch(() => {});
      });
      try {
        const positions = await page.evaluate(async () => {
          const slider = document.getElementById('slider');
          const steps = [3660, 3720, 3780, 3840, 3900, 3960, 4020, 4080, 4140, 4200];
          for (const v of steps) {
            slider.value = String(v);
            slider.dispatchEvent(new Event('input'));
            await new Promise((r) => setTimeout(r, v === 3900 ? 200 : 0));
          }
          return steps.length;
        });
        await page.waitForFunction((lon) => {
          const l = Number(document.getElementById('subsolar').getAttribute('data-lon'));
          return Math.abs(((((l - lon) % 360) + 540) % 360) - 180 + 2.5) < 0.02;
        }, base.lon, { timeout: WAIT });
        await page.waitForTimeout(2000); // the slow answer would have arrived by now
        const last = await sunAt(page);
        const moved = lonStep(base.lon, last.lon);
        assert(Math.abs(moved + 2.5) < 0.02, `shows the Sun ${moved}° from +1 h, not the last position's -2.5°`);
        assert(asked <= positions, `${asked} terminator requests for ${positions} slider positions`);
        assert(aborted >= 1, 'no stale request was aborted');
        return `${asked} requests for ${positions} positions, ${aborted} aborted`;
      } finally {
        await page.unroute('**/v1/terminator');
        page.off('request', onRequest);
        page.off('requestfailed', onFailed);
        await page.fill('#slider', '0');
        await page.dispatchEvent('#slider', 'input');
      }
    });

    await check('3-D view is drawn on the canvas', async () => {
      const stats = await page.evaluate(() => {
        const c = document.getElementById('view3d');
        const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
        const colours = new Set();
        for (let i = 0; i < d.length; i += 4 * 97) colours.add(`${d[i]},${d[i + 1]},${d[i + 2]}`);
        return { w: c.width, h: c.height, colours: colours.size };
      });
      assert(stats.w > 100 && stats.h > 100, `canvas is ${stats.w}x${stats.h}`);
      assert(stats.colours > 20, `canvas looks blank (${stats.colours} colours)`);
      return `${stats.w}x${stats.h}, ${stats.colours} sampled colours`;
    });

    await check('zoom and pan change the viewBox', async () => {
      const vb0 = await page.getAttribute('#map', 'viewBox');
      await page.click('#zoom-in');
      const vb1 = await page.getAttribute('#map', 'viewBox');
      assert(Number(vb1.split(' ')[2]) < Number(vb0.split(' ')[2]), `zoom in: ${vb0} -> ${vb1}`);
      const box = await page.locator('#map').boundingBox();
      await page.mouse.move(box.x + box.width / 2, box.y + box.height / 2);
      await page.mouse.down();
      await page.mouse.move(box.x + box.width / 2 + 60, box.y + box.height / 2 + 20, { steps: 5 });
      await page.mouse.up();
      const vb2 = await page.getAttribute('#map', 'viewBox');
      assert(vb2 !== vb1, 'dragging did not pan');
      const hasTarget = await page.getAttribute('#target', 'visibility');
      assert(hasTarget !== 'visible', 'a drag set a target');
      await page.click('#zoom-reset');
      const vb3 = await page.getAttribute('#map', 'viewBox');
      assert(vb3 === '-180 -90 360 180', `reset gave ${vb3}`);
      return `${vb0} -> ${vb1} -> ${vb2} -> ${vb3}`;
    });

    await check('play moves the satellite marker along the track', async () => {
      const t0 = await page.getAttribute('#subpoint', 'transform');
      await page.click('#play');
      await page.waitForTimeout(1200);
      await page.click('#play');
      const t1 = await page.getAttribute('#subpoint', 'transform');
      const offset = await page.textContent('#slider-out');
      assert(t0 !== t1, 'the marker did not move');
      assert(offset.trim() !== '+00:00 h', `slider still at ${offset}`);
      await page.fill('#slider', '0');
      await page.dispatchEvent('#slider', 'change');
      await page.waitForFunction(() => document.getElementById('slider-out').textContent.startsWith('+00:00'), null, { timeout: WAIT });
      return `moved to ${offset.trim()}`;
    });

    await check('a Molniya element set changes the track', async () => {
      const before = await trackDs(page);
      await drawTle(page, MERIDIAN);
      await waitDrawn(page, 'MERIDIAN 7');
      await page.waitForFunction((b) => [...document.querySelectorAll('path.track')].map((p) => p.getAttribute('d')).join('|') !== b, before, { timeout: WAIT });
      const n = await page.$$eval('path.track', (ps) => ps.length);
      const fp = await page.$$eval('path.footprint', (ps) => ps.length);
      assert(fp > 0, 'no footprint for the Molniya orbit');
      await page.screenshot({ path: path.join(ARTIFACTS, 'molniya-1280x800.png') });
      return `${n} track parts, ${fp} footprint polygon(s)`;
    });

    await check('a malformed element set shows the reason inline and keeps the map', async () => {
      expectedConsole = (text, url) => /status of 422/.test(text) && new URL(url || BASE).pathname.startsWith('/v1/');
      await drawTle(page, ISS_BAD);
      await page.waitForSelector('#tle-error:not([hidden])', { timeout: WAIT });
      await page.waitForTimeout(250); // let the browser's log of the 422 arrive while it is expected
      const text = (await page.textContent('#tle-error')).replace(/\s+/g, ' ');
      assert(text.includes('line 3'), `no "line 3" in: ${text}`);
      assert(/column/.test(text), `no "column" in: ${text}`);
      const land = await page.$$eval('#land path', (ps) => ps.length);
      assert(land > 0, 'the land is gone');
      const visible = await page.locator('svg#map').isVisible();
      assert(visible, 'the map is hidden');
      await page.screenshot({ path: path.join(ARTIFACTS, 'malformed-1280x800.png') });
      return text.slice(0, 120);
    });

    await check('a click inside the footprint solves a visible attitude', async () => {
      await drawTle(page, ISS);
      await waitDrawn(page, 'ISS (ZARYA)');
      assert(await page.locator('#tle-error').isHidden(), 'the error is still shown after a good set');
      const star = await page.locator('#subpoint').boundingBox();
      const map = await page.locator('#map').boundingBox();
      const cx = star.x + star.width / 2;
      const cy = star.y + star.height / 2;
      // a few pixels from the star, towards the middle of the map
      const x = cx + (cx < map.x + map.width / 2 ? 6 : -6);
      const y = cy + (cy < map.y + map.height / 2 ? 5 : -5);
      await page.mouse.click(x, y);
      await page.waitForSelector('#attitude[data-visible]', { timeout: WAIT });
      const visible = await page.getAttribute('#attitude', 'data-visible');
      const text = (await page.textContent('#attitude')).replace(/\s+/g, ' ');
      assert(visible === 'yes', `not visible: ${text}`);
      assert(/Visible: yes/.test(text), `no "Visible: yes" in: ${text}`);
      assert(/Pointing error \(deg\)/.test(text), `no pointing error in: ${text}`);
      assert(/Quaternion body→LVLH/.test(text) && /Rotations XZY/.test(text), `incomplete result: ${text}`);
      assert(await page.getAttribute('#target', 'visibility') === 'visible', 'no target star');
      await page.waitForTimeout(300);
      await page.screenshot({ path: path.join(ARTIFACTS, 'attitude-1280x800.png'), fullPage: true });
      const err = text.match(/Pointing error \(deg\)\s*([^\s]+)/);
      return `pointing error ${err ? err[1] : '?'} deg`;
    });

    // The catalog endpoint: skipped only when the server does not have it (404).
    const probe = await context.request.post(`${BASE}/v1/positions`, { data: { tle: ISS, time: '2023-07-05T03:00:00Z' } });
    if (probe.status() === 404) {
      console.log('SKIPPED: /v1/positions not available (404)');
    } else {
      await check('catalog mode draws 2 dots and reports 1 error', async () => {
        await page.fill('#catalog', CATALOG);
        await page.click('#catalog-draw');
        await page.waitForFunction(() => {
          const s = document.getElementById('catalog-status');
          return s.dataset.count != null || /answered|error|Error/.test(s.textContent) && !/Computing/.test(s.textContent);
        }, null, { timeout: WAIT });
        const status = (await page.textContent('#catalog-status')).trim();
        const dots = await page.$$eval('circle.catalog-dot', (cs) => cs.length);
        const errors = await page.getAttribute('#catalog-status', 'data-errors');
        assert(dots === 2, `${dots} dots (${status})`);
        assert(errors === '1' && /1 error\b/.test(status), `errors: ${errors} (${status})`);
        await page.screenshot({ path: path.join(ARTIFACTS, 'catalog-1280x800.png') });
        return status;
      });

      await check('close approaches: Iridium 33 meets Cosmos 2251, both tracks drawn', async () => {
        const tle = await page.inputValue('#tle');
        const time = await page.inputValue('#time');
        await page.fill('#tle', IRIDIUM_33);
        await page.fill('#time', '2009-02-10T12:00:00');
        await page.fill('#catalog', COSMOS_2251);
        await page.click('#approaches-find');
        await page.waitForFunction(() => {
          const s = document.getElementById('approaches-status');
          return s.dataset.count != null || /:/.test(s.textContent) && !/Screening/.test(s.textContent);
        }, null, { timeout: WAIT });
        const status = (await page.textContent('#approaches-status')).trim();
        const rows = await page.$$eval('#approaches button', (bs) => bs.map((b) => [b.textContent, Number(b.dataset.miss)]));
        assert(rows.length === 1, `${rows.length} rows (${status})`);
        assert(Math.abs(rows[0][1] - 0.698) < 0.001 && /16:55:59/.test(rows[0][0]) && /COSMOS 2251/.test(rows[0][0]), `row: ${rows[0][0]}`);
        await page.click('#approaches button');
        await page.waitForFunction(() => document.getElementById('approaches-status').dataset.tracks != null, null, { timeout: WAIT });
        const primary = await page.$$eval('path.approach-primary', (ps) => ps.length);
        const secondary = await page.$$eval('path.approach-secondary', (ps) => ps.length);
        assert(primary >= 1 && secondary >= 1, `tracks: ${primary} and ${secondary}`);
        await page.screenshot({ path: path.join(ARTIFACTS, 'approaches-1280x800.png') });
        // Back to the drawing the later checks expect.
        await page.fill('#tle', tle);
        await page.fill('#time', time);
        await page.fill('#catalog', '');
        return rows[0][0];
      });
    }

    // The ground station: Paris, the drawing at a fixed time, 48 h of passes.
    const STATION = { lat_deg: 48.85, lon_deg: 2.35, alt_m: 35 };
    const STATION_START = '2023-07-05T00:00:00Z';
    const passesBody = { tle: ISS, model: 'sgp4', strict: true, earth: 'wgs84', observer: STATION,
      start: STATION_START, duration_s: 172800, min_elevation_deg: 0, track_step_s: 60 };
    let apiPasses = [];
    let stationUrl = '';

    await check('a station out of range is refused next to its field, asking nothing of the API', async () => {
      let asked = 0;
      const onRequest = (req) => { if (req.url().endsWith('/v1/passes')) asked++; };
      page.on('request', onRequest);
      try {
        await page.fill('#st-lat', '95');
        await page.fill('#st-lon', '2.35');
        await page.click('#st-set');
        await page.waitForSelector('#st-error:not([hidden])', { timeout: WAIT });
        const text = (await page.textContent('#st-error')).replace(/\s+/g, ' ');
        assert(/Latitude/.test(text) && /−90/.test(text), `the error says "${text}"`);
        assert(await page.getAttribute('#st-lat', 'aria-invalid') === 'true', 'the latitude is not marked invalid');
        await page.fill('#st-lat', '48.85');
        await page.fill('#st-freq', '-1');
        await page.click('#st-set');
        await page.waitForFunction(() => /Downlink/.test(document.getElementById('st-error').textContent), null, { timeout: WAIT });
        assert(await page.getAttribute('#st-lat', 'aria-invalid') == null, 'the latitude is still marked invalid');
        assert(await page.isHidden('#passes-card'), 'the passes card is shown without a station');
        assert(asked === 0, `${asked} pass requests`);
        return text;
      } finally {
        page.off('request', onRequest);
      }
    });

    await check('a typed station lists the passes of /v1/passes one for one, in the URL and local storage', async () => {
      await page.fill('#time', STATION_START.slice(0, 19));
      await drawTle(page, ISS);
      await waitDrawn(page, 'ISS (ZARYA)');
      await page.fill('#st-lat', String(STATION.lat_deg));
      await page.fill('#st-lon', String(STATION.lon_deg));
      await page.fill('#st-alt', String(STATION.alt_m));
      await page.fill('#st-freq', '');
      await page.click('#st-set');
      const res = await context.request.post(`${BASE}/v1/passes`, { data: passesBody });
      assert(res.status() === 200, `/v1/passes answered ${res.status()}`);
      apiPasses = (await res.json()).passes;
      assert(apiPasses.length > 5, `only ${apiPasses.length} passes from the API`);
      await page.waitForFunction((n) => document.querySelectorAll('#passes tbody tr').length === n
        && Date.parse(document.getElementById('passes').dataset.start) === Date.parse('2023-07-05T00:00:00Z'),
      apiPasses.length, { timeout: WAIT });
      const rows = await page.$$eval('#passes tbody tr', (trs) => trs.map((tr) => ({
        aos: tr.dataset.aos, tca: tr.dataset.tca, los: tr.dataset.los, maxEl: Number(tr.dataset.maxElevationDeg),
        azRate: Number(tr.dataset.maxAzimuthRateDegS),
        cells: [...tr.cells].map((td) => td.textContent.replace(/\s+/g, ' ').trim()),
      })));
      assert(rows.length === apiPasses.length, `${rows.length} rows for ${apiPasses.length} passes`);
      rows.forEach((r, i) => {
        const p = apiPasses[i];
        assert(r.aos === p.aos && r.tca === p.tca && r.los === p.los, `row ${i + 1}: ${r.aos} ${r.tca} ${r.los} against ${p.aos} ${p.tca} ${p.los}`);
        assert(r.maxEl === p.max_elevation_deg, `row ${i + 1}: max elevation ${r.maxEl} against ${p.max_elevation_deg}`);
        // what is shown: UTC to the second, max elevation, duration, visibility
        assert(r.cells[1].startsWith(`${p.aos.slice(0, 10)} ${p.aos.slice(11, 19)} UTC`), `row ${i + 1} AOS cell "${r.cells[1]}"`);
        assert(r.cells[2].startsWith(`${p.tca.slice(11, 19)} UTC`) && r.cells[3].startsWith(`${p.los.slice(11, 19)} UTC`),
          `row ${i + 1} TCA/LOS cells "${r.cells[2]}", "${r.cells[3]}"`);
        assert(r.cells[4] === p.max_elevation_deg.toFixed(1), `row ${i + 1} max el cell "${r.cells[4]}"`);
        assert(r.azRate === p.max_azimuth_rate_deg_s && r.cells[5] === p.max_azimuth_rate_deg_s.toFixed(2),
          `row ${i + 1} max azimuth rate ${r.azRate} "${r.cells[5]}" against ${p.max_azimuth_rate_deg_s}`);
        const m = Math.floor(p.duration_s / 60);
        assert(r.cells[6].startsWith(`${m} min`), `row ${i + 1} duration cell "${r.cells[6]}" for ${p.duration_s} s`);
        assert(r.cells[7].startsWith(p.visibility.type), `row ${i + 1} visibility "${r.cells[7]}", API ${p.visibility.type}`);
        for (const w of p.visibility.windows) {
          const span = `${w.start.slice(11, 19)}–${w.end.slice(11, 19)} UTC`;
          assert(r.cells[7].includes(span), `row ${i + 1} visibility "${r.cells[7]}" lacks the window ${span}`);
        }
      });
      stationUrl = page.url();
      const q = new URL(stationUrl).searchParams;
      assert(q.get('lat') === '48.85' && q.get('lon') === '2.35' && q.get('alt') === '35', `URL ${stationUrl}`);
      const stored = JSON.parse(await page.evaluate(() => localStorage.getItem('satrack.station')));
      assert(stored && stored.lat === 48.85 && stored.lon === 2.35, `local storage holds ${JSON.stringify(stored)}`);
      const types = apiPasses.map((p) => p.visibility.type);
      return `${rows.length} rows equal to the API's passes (${types.filter((t) => t === 'visible').length} visible)`;
    });

    await check('opening a pass draws its sky plot: the track, and AOS, TCA and LOS where the pass says', async () => {
      const i = 1;
      await page.click(`#passes tbody tr[data-index="${i}"] button`);
      await page.waitForFunction((k) => document.querySelector(`#passes tr[data-index="${k}"] button`).getAttribute('aria-pressed') === 'true'
        && document.querySelector('#skyplot path.sky-track') != null
        && document.getElementById('skyplot-title').textContent.includes('from'), i, { timeout: WAIT });
      const p = apiPasses[i];
      const plot = await page.evaluate(() => {
        const mark = (name) => {
          const c = document.querySelector(`#skyplot [data-event="${name}"] circle`);
          const label = c.parentNode.querySelector('text').textContent;
          return { x: Number(c.getAttribute('cx')), y: Number(c.getAttribute('cy')), label };
        };
        const track = document.querySelector('#skyplot path.sky-track');
        return {
          samples: Number(track.dataset.samples), d: track.getAttribute('d'),
          aos: mark('AOS'), tca: mark('TCA'), los: mark('LOS'),
          selected: document.querySelector('#passes tr.selected').dataset.index,
        };
      });
      assert(plot.selected === String(i), `row ${plot.selected} is marked selected`);
      assert(plot.samples > 100, `${plot.samples} samples in the sky track`);
      // north up, east right, the zenith at the centre and the horizon at radius 100
      const azOf = (m) => (Math.atan2(m.x, -m.y) * 180 / Math.PI + 360) % 360;
      const elOf = (m) => 90 - Math.hypot(m.x, m.y) * 0.9;
      const near = (a, b) => Math.abs(lonStep(a, b)) < 0.2;
      assert(near(azOf(plot.aos), p.aos_azimuth_deg) && Math.abs(elOf(plot.aos)) < 0.2, `AOS drawn at ${azOf(plot.aos)}°, ${elOf(plot.aos)}°`);
      assert(near(azOf(plot.los), p.los_azimuth_deg) && Math.abs(elOf(plot.los)) < 0.2, `LOS drawn at ${azOf(plot.los)}°`);
      assert(near(azOf(plot.tca), p.tca_azimuth_deg) && Math.abs(elOf(plot.tca) - p.max_elevation_deg) < 0.2,
        `TCA drawn at ${azOf(plot.tca)}°, ${elOf(plot.tca)}° for ${p.tca_azimuth_deg}°, ${p.max_elevation_deg}°`);
      assert(plot.aos.label === 'AOS' && plot.tca.label === 'TCA' && plot.los.label === 'LOS', 'unlabelled events');
      // the track starts and ends at AOS and LOS
      const first = plot.d.match(/^M(-?[\d.]+),(-?[\d.]+)/);
      const last = plot.d.match(/L(-?[\d.]+),(-?[\d.]+)$/);
      assert(Math.hypot(first[1] - plot.aos.x, first[2] - plot.aos.y) < 0.05, `the track starts at ${first[0]}`);
      assert(Math.hypot(last[1] - plot.los.x, last[2] - plot.los.y) < 0.05, `the track ends at ${last[0]}`);
      const note = await page.textContent('#doppler-caption');
      assert(/frequency/.test(note), `without a frequency the Doppler chart says "${note}"`);
      return `pass ${i + 1}: ${plot.samples} samples, AOS ${azOf(plot.aos).toFixed(1)}°, TCA ${elOf(plot.tca).toFixed(1)}° high`;
    });

    await check('with a frequency the Doppler curve is drawn: higher received frequency approaching, lower receding', async () => {
      await page.fill('#st-freq', '437.8');
      await page.click('#st-set');
      await page.waitForFunction(() => document.getElementById('doppler').dataset.state === 'drawn', null, { timeout: WAIT });
      const p = apiPasses[0];
      const d = await page.evaluate(() => {
        const curve = document.querySelector('#doppler path.doppler-curve');
        const zero = document.querySelector('#doppler line.dop-zero');
        const pts = [...curve.getAttribute('d').matchAll(/[ML](-?[\d.]+),(-?[\d.]+)/g)].map((m) => [Number(m[1]), Number(m[2])]);
        return {
          pts, zeroY: Number(zero.getAttribute('y1')), samples: Number(curve.dataset.samples),
          sky: Number(document.querySelector('#skyplot path.sky-track').dataset.samples),
          title: document.getElementById('doppler-title').textContent,
        };
      });
      assert(d.samples > 100 && d.samples === d.sky && d.pts.length === d.samples, `${d.pts.length} points, ${d.samples} samples, sky ${d.sky}`);
      assert(d.pts[0][1] < d.zeroY && d.pts[d.pts.length - 1][1] > d.zeroY, 'the curve does not fall from above zero to below');
      for (let k = 1; k < d.pts.length; k++) assert(d.pts[k][0] > d.pts[k - 1][0], 'time does not increase along the curve');
      // the shift at AOS against /v1/ephemeris at the same time and frequency
      const res = await context.request.post(`${BASE}/v1/ephemeris`, {
        data: { tle: ISS, observer: STATION, times: [p.aos], frequency_hz: 437.8e6 },
      });
      assert(res.status() === 200, `/v1/ephemeris answered ${res.status()}`);
      const shift = (await res.json()).points[0].doppler_shift_hz;
      assert(shift > 0 && d.title.includes(`${(shift / 1000).toFixed(2)} kHz at AOS`), `title "${d.title}", API ${shift} Hz`);
      assert(new URL(page.url()).searchParams.get('mhz') === '437.8', `URL ${page.url()}`);
      stationUrl = page.url();
      await page.screenshot({ path: path.join(ARTIFACTS, 'station-1280x800.png') });
      await page.screenshot({ path: path.join(ARTIFACTS, 'station-1280x800-full.png'), fullPage: true });
      const sw = await page.evaluate(() => document.documentElement.scrollWidth - window.innerWidth);
      assert(sw <= 0, `the page scrolls ${sw}px sideways`);
      return d.title;
    });

    await check('the countdown, the live look angles and the station circles follow the slider', async () => {
      const p = apiPasses[0];
      const t0 = Date.parse(STATION_START);
      // the slider moves by whole minutes: a minute or two before AOS, and the minute nearest TCA
      const before = Math.floor((Date.parse(p.aos) - t0) / 60000) * 60 - 60;
      const during = Math.round((Date.parse(p.tca) - t0) / 60000) * 60;
      const state = async () => page.evaluate(() => {
        const sub = document.getElementById('subpoint');
        const lat = Number(sub.getAttribute('data-lat')), lon = Number(sub.getAttribute('data-lon'));
        const circle = document.querySelector('path.station-horizon');
        return {
          countdown: document.getElementById('st-countdown').textContent,
          live: document.getElementById('st-live').textContent,
          inside: circle ? circle.isPointInFill(new DOMPoint(lon, -lat)) : null,
          now: document.getElementById('sky-now').getAttribute('visibility'),
          dop: document.getElementById('dop-now').getAttribute('visibility'),
        };
      });
      const move = async (s) => {
        await page.fill('#slider', String(Math.round(s)));
        await page.dispatchEvent('#slider', 'input');
        await page.dispatchEvent('#slider', 'change');
      };
      await move(before);
      await page.waitForFunction(() => /below the mask/.test(document.getElementById('st-live').textContent), null, { timeout: WAIT });
      const a = await state();
      const left = Date.parse(p.aos) - (t0 + before * 1000);
      const mmss = `0${Math.floor(Math.round(left / 1000) / 60)} min ${String(Math.round(left / 1000) % 60).padStart(2, '0')} s`;
      assert(a.countdown.startsWith(`Next AOS (pass 1) in ${mmss}`), `countdown "${a.countdown}", AOS in ${left} ms`);
      assert(a.inside === false, 'the subpoint is inside the 0° circle two minutes before AOS');
      assert(a.now === 'hidden' && a.dop === 'hidden', 'the sky plot shows the satellite before AOS');
      await move(during);
      await page.waitForFunction(() => /in view/.test(document.getElementById('st-live').textContent), null, { timeout: WAIT });
      const b = await state();
      assert(/^Pass 1 in progress: LOS in/.test(b.countdown), `countdown "${b.countdown}"`);
      assert(b.inside === true, 'the subpoint is outside the 0° circle at TCA');
      assert(b.now === 'visible' && b.dop === 'visible', 'the sky plot or the Doppler chart does not show the shown time');
      assert(/Doppler shift \(kHz\)/.test(b.live) && /Received \(MHz\)\s*437\.8/.test(b.live), `live readout "${b.live}"`);
      const shown = b.live.match(/Azimuth \/ elevation \(deg\)([\d.]+) \/ (-?[\d.]+)/);
      const res = await context.request.post(`${BASE}/v1/ephemeris`, {
        data: { tle: ISS, observer: STATION, times: [new Date(t0 + during * 1000).toISOString()] },
      });
      const look = (await res.json()).points[0];
      assert(shown[1] === look.azimuth_deg.toFixed(2) && shown[2] === look.elevation_deg.toFixed(2),
        `look angles shown ${shown[1]}, ${shown[2]}; API ${look.azimuth_deg}, ${look.elevation_deg}`);
      assert(look.elevation_deg > 0, `the satellite is at ${look.elevation_deg}° near TCA`);
      return `${a.countdown} / ${b.countdown}`;
    });

    await check('with a 10° mask: the passes above it, and the mask circle as wide as the footprint at 10°', async () => {
      await page.fill('#mask', '10');
      await page.click('#draw');
      const res = await context.request.post(`${BASE}/v1/passes`, { data: { ...passesBody, min_elevation_deg: 10 } });
      const above = (await res.json()).passes;
      await page.waitForFunction((aos) => [...document.querySelectorAll('#passes tbody tr')].map((tr) => tr.dataset.aos).join() === aos
        && document.querySelector('path.station-mask') != null, above.map((p) => p.aos).join(), { timeout: WAIT });
      const shown = await page.evaluate(() => {
        const ring = (sel) => {
          const d = document.querySelector(sel).getAttribute('d').split('Z')[0];
          return [...d.matchAll(/[ML](-?[\d.]+),(-?[\d.]+)/g)].map((m) => [Number(m[1]), -Number(m[2])]);
        };
        return {
          time: document.getElementById('shown-time').textContent.replace(' UTC', 'Z').replace(' ', 'T'),
          horizon: ring('path.station-horizon'), mask: ring('path.station-mask'),
        };
      });
      const fp = await context.request.post(`${BASE}/v1/footprint`, {
        data: { tle: ISS, time: shown.time, min_elevation_deg: 10 },
      });
      const lambda = (await fp.json()).properties.earth_central_angle_deg;
      const rad = Math.PI / 180;
      const angle = ([lon, lat]) => Math.acos(Math.sin(STATION.lat_deg * rad) * Math.sin(lat * rad)
        + Math.cos(STATION.lat_deg * rad) * Math.cos(lat * rad) * Math.cos((lon - STATION.lon_deg) * rad)) / rad;
      const maskAngles = shown.mask.map(angle);
      const horizonAngles = shown.horizon.map(angle);
      assert(maskAngles.every((a) => Math.abs(a - lambda) < 0.3), `mask circle at ${Math.min(...maskAngles)}–${Math.max(...maskAngles)}° for λ ${lambda}°`);
      assert(Math.min(...horizonAngles) > Math.max(...maskAngles) + 5, 'the 0° circle is not outside the mask circle');
      return `${above.length} passes above 10°; mask circle ${maskAngles[0].toFixed(3)}° from the station, footprint λ ${lambda.toFixed(3)}°`;
    });

    await check('a horizon mask in the station form masks the passes and is drawn on the sky plot; a click adds a point', async () => {
      const mask = [[0, 15], [90, 25], [180, 5], [270, 12]];
      await page.fill('#st-horizon', mask.map(([a, e]) => `${a} ${e}`).join('\n'));
      await page.click('#st-set');
      const res = await context.request.post(`${BASE}/v1/passes`, {
        data: { ...passesBody, min_elevation_deg: 10, observer: { ...STATION, horizon: mask } },
      });
      assert(res.status() === 200, `/v1/passes answered ${res.status()}`);
      const masked = (await res.json()).passes;
      await page.waitForFunction((aos) => [...document.querySelectorAll('#passes tbody tr')].map((tr) => tr.dataset.aos).join() === aos
        && document.querySelector('#skyplot path.sky-horizon-mask') != null, masked.map((p) => p.aos).join(), { timeout: WAIT });
      // the mask line, point by point, against the mask interpolated here (linear in azimuth, through north)
      const at = (az) => {
        const s = [...mask].sort((a, b) => a[0] - b[0]);
        for (let k = 0; k < s.length; k++) {
          const a = s[k], b = s[(k + 1) % s.length];
          const span = ((b[0] - a[0]) % 360 + 360) % 360;
          const into = ((az - a[0]) % 360 + 360) % 360;
          if (into <= span) return a[1] + (b[1] - a[1]) * into / span;
        }
        return NaN;
      };
      const drawn = await page.evaluate(() => {
        const path = document.querySelector('#skyplot path.sky-horizon-mask');
        const line = path.getAttribute('d').split('Z')[0];
        return { points: Number(path.dataset.points), xy: [...line.matchAll(/[ML](-?[\d.]+),(-?[\d.]+)/g)].map((m) => [Number(m[1]), Number(m[2])]) };
      });
      assert(drawn.points === mask.length && drawn.xy.length >= 360, `${drawn.points} points, ${drawn.xy.length} vertices`);
      let worst = 0;
      for (const [x, y] of drawn.xy) {
        const az = (Math.atan2(x, -y) * 180 / Math.PI + 360) % 360;
        worst = Math.max(worst, Math.abs(90 - Math.hypot(x, y) * 0.9 - at(az)));
      }
      assert(worst < 0.05, `the mask line is ${worst}° off the mask`);
      // a click on the sky plot, in picking mode, adds the direction under it
      await page.click('#st-horizon-pick');
      await page.locator('#skyplot').scrollIntoViewIfNeeded();
      const target = await page.evaluate(() => {
        const svg = document.getElementById('skyplot');
        const r = 100 * (90 - 30) / 90, a = 45 * Math.PI / 180;
        const p = new DOMPoint(r * Math.sin(a), -r * Math.cos(a)).matrixTransform(svg.getScreenCTM());
        return { x: p.x, y: p.y };
      });
      await page.mouse.click(target.x, target.y);
      const typed = (await page.inputValue('#st-horizon')).trim().split('\n');
      const [az, el] = typed[typed.length - 1].split(' ').map(Number);
      assert(typed.length === mask.length + 1 && Math.abs(az - 45) < 0.6 && Math.abs(el - 30) < 0.6, `the click added "${typed[typed.length - 1]}"`);
      await page.click('#st-horizon-pick');
      // the clicked point is the station's once set: the passes follow the five-point mask, and the line has it
      await page.click('#st-set');
      const five = [...mask, [az, el]];
      const fiveRes = await context.request.post(`${BASE}/v1/passes`, {
        data: { ...passesBody, min_elevation_deg: 10, observer: { ...STATION, horizon: five } },
      });
      const fivePasses = (await fiveRes.json()).passes;
      await page.waitForFunction((aos) => [...document.querySelectorAll('#passes tbody tr')].map((tr) => tr.dataset.aos).join() === aos
        && document.querySelector('#skyplot path.sky-horizon-mask')?.dataset.points === '5', fivePasses.map((p) => p.aos).join(), { timeout: WAIT });
      await page.fill('#st-horizon', '');
      await page.click('#st-set');
      const bare = (await (await context.request.post(`${BASE}/v1/passes`, { data: { ...passesBody, min_elevation_deg: 10 } })).json()).passes;
      await page.waitForFunction((aos) => [...document.querySelectorAll('#passes tbody tr')].map((tr) => tr.dataset.aos).join() === aos,
        bare.map((p) => p.aos).join(), { timeout: WAIT });
      return `${masked.length} passes over the mask; the line within ${worst.toFixed(3)}° of it; a click added ${az}°, ${el}°, and ${fivePasses.length} passes over the five points`;
    });

    await check('with a flip-mount rotator a pass that flips or goes overhead shows its rotator path, mode and wrap as /v1/passes gives them', async () => {
      await page.selectOption('#st-rotator', '0,360,180');
      await page.click('#st-set');
      const flipMount = { azimuth_range_deg: [0, 360], elevation_range_deg: [0, 180] };
      const modes = (await (await context.request.post(`${BASE}/v1/passes`, {
        data: { ...passesBody, min_elevation_deg: 10, observer: { ...STATION, rotator: flipMount } },
      })).json()).passes;
      await page.waitForFunction((aos) => [...document.querySelectorAll('#passes tbody tr')].map((tr) => tr.dataset.aos).join() === aos
        && document.getElementById('rotator').dataset.state === 'drawn', modes.map((p) => p.aos).join(), { timeout: WAIT });
      const rows = await page.$$eval('#passes tbody tr', (trs) => trs.map((tr) => ({ aos: tr.dataset.aos, los: tr.dataset.los, el: Number(tr.dataset.maxElevationDeg) })));
      // the highest of the passes the mount does not follow plainly
      const other = modes.map((p, k) => [p, k]).filter(([p]) => p.rotator.mode !== 'normal');
      assert(other.length > 0, `every pass normal: ${modes.map((p) => p.rotator.mode)}`);
      const i = other.reduce((best, [p, k]) => (p.max_elevation_deg > modes[best].max_elevation_deg ? k : best), other[0][1]);
      await page.click(`#passes tbody tr[data-index="${i}"] button`);
      await page.waitForFunction((aos) => document.getElementById('rotator').dataset.state === 'drawn'
        && document.getElementById('rotator').dataset.aos === aos
        && document.querySelector('#skyplot path.sky-rotator') != null, rows[i].aos, { timeout: WAIT });
      const aosMs = Date.parse(rows[i].aos), losMs = Date.parse(rows[i].los);
      const res = await context.request.post(`${BASE}/v1/passes`, {
        data: {
          ...passesBody, observer: { ...STATION, rotator: flipMount },
          start: new Date(aosMs - 30000).toISOString(), duration_s: (losMs - aosMs) / 1000 + 60, min_elevation_deg: 10,
          track_step_s: Math.max(1, (losMs - aosMs) / 1000 / 240),
        },
      });
      assert(res.status() === 200, `/v1/passes answered ${res.status()}`);
      const pass = (await res.json()).passes.find((p) => Math.abs(Date.parse(p.aos) - aosMs) < 1000);
      const shown = await page.evaluate(() => {
        const svg = document.getElementById('rotator');
        const sky = document.querySelector('#skyplot path.sky-rotator');
        return {
          mode: svg.dataset.mode, wrap: Number(svg.dataset.wrap), samples: Number(svg.querySelector('path.rot-az').dataset.samples),
          skyMode: sky.dataset.mode, skySamples: Number(sky.dataset.samples), title: document.getElementById('rotator-title').textContent,
          hidden: document.getElementById('rotator-fig').hidden,
        };
      });
      assert(!shown.hidden, 'the rotator chart is hidden');
      assert(shown.mode === pass.rotator.mode && shown.skyMode === pass.rotator.mode && shown.wrap === pass.rotator.wrap_deg,
        `shown ${shown.mode} wrap ${shown.wrap}; API ${pass.rotator.mode} wrap ${pass.rotator.wrap_deg}`);
      assert(shown.samples === pass.track.length && shown.skySamples === pass.track.length, `${shown.samples} samples for ${pass.track.length}`);
      // the path on the sky plot, vertex by vertex: where each command points (an elevation over 90° looks
      // the other way), at the plot's radius 100 for the horizon and 0 for the zenith
      const drawn = await page.evaluate(() => [...document.querySelector('#skyplot path.sky-rotator').getAttribute('d')
        .matchAll(/[ML](-?[\d.]+),(-?[\d.]+)/g)].map((m) => [Number(m[1]), Number(m[2])]));
      assert(drawn.length === pass.track.length, `the rotator path has ${drawn.length} vertices for ${pass.track.length} commands`);
      let off = 0;
      pass.track.forEach((q, k) => {
        const over = q.rotator_elevation_deg > 90;
        const az = (q.rotator_azimuth_deg + (over ? 180 : 0)) * Math.PI / 180;
        const r = 100 * (90 - (over ? 180 - q.rotator_elevation_deg : q.rotator_elevation_deg)) / 90;
        off = Math.max(off, Math.hypot(drawn[k][0] - r * Math.sin(az), drawn[k][1] + r * Math.cos(az)));
      });
      assert(off < 0.01, `the rotator path is ${off} off the commands`);
      await page.selectOption('#st-rotator', '');
      await page.click('#st-set');
      await page.waitForFunction(() => document.getElementById('rotator-fig').hidden, null, { timeout: WAIT });
      return `pass ${i + 1} (${rows[i].el.toFixed(1)}° high): ${shown.title}; the sky path within ${off.toFixed(4)} of the commands`;
    });

    await check('choosing the station on the map moves it there; its link reproduces the view', async () => {
      await page.click('#st-pick');
      assert(await page.getAttribute('#st-pick', 'aria-pressed') === 'true', 'the pick button is not pressed');
      await page.click('#zoom-reset');
      await page.locator('#map').scrollIntoViewIfNeeded();
      // 10°E 50°N on the whole-world map
      const box = await page.locator('#map').boundingBox();
      await page.mouse.click(box.x + box.width * (190 / 360), box.y + box.height * (40 / 180));
      await page.waitForFunction(() => document.getElementById('st-pick').getAttribute('aria-pressed') === 'false', null, { timeout: WAIT });
      const lat = Number(await page.inputValue('#st-lat'));
      const lon = Number(await page.inputValue('#st-lon'));
      assert(Math.abs(lat - 50) < 1 && Math.abs(lon - 10) < 1, `station chosen at ${lat}, ${lon}`);
      const mark = await page.evaluate(() => {
        const e = document.getElementById('station');
        return { v: e.getAttribute('visibility'), lat: Number(e.getAttribute('data-lat')), lon: Number(e.getAttribute('data-lon')) };
      });
      assert(mark.v === 'visible' && mark.lat === lat && mark.lon === lon, `station marker ${JSON.stringify(mark)}`);
      const q = new URL(page.url()).searchParams;
      assert(Number(q.get('lat')) === lat && Number(q.get('lon')) === lon, `URL ${page.url()}`);
      await page.waitForFunction(() => document.getElementById('st-live').textContent !== '', null, { timeout: WAIT });
      // the page opened with no station in its URL takes the chosen point from local storage, into its URL;
      // the earlier link, opened afresh, shows the typed station again
      const other = await context.newPage();
      watch(other);
      await other.goto(`${BASE}/`, { waitUntil: 'load' });
      await other.waitForFunction(() => new URLSearchParams(location.search).has('lat'), null, { timeout: WAIT });
      const restored = new URL(other.url()).searchParams;
      assert(Number(restored.get('lat')) === lat && Number(restored.get('lon')) === lon, `from local storage: ${other.url()}`);
      assert(Number(await other.inputValue('#st-lat')) === lat, 'the form lacks the stored station');
      await other.close();
      // in a browser of its own, in Paris, where the table's local times are two hours ahead
      const paris = await newContext({ timezoneId: 'Europe/Paris' });
      try {
        const linked = await paris.newPage();
        watch(linked);
        await linked.goto(stationUrl, { waitUntil: 'load' });
        await linked.fill('#time', STATION_START.slice(0, 19));
        await linked.click('#draw');
        await linked.waitForFunction((n) => document.querySelectorAll('#passes tbody tr').length === n
          && Date.parse(document.getElementById('passes').dataset.start) === Date.parse('2023-07-05T00:00:00Z')
          && document.getElementById('doppler').dataset.state === 'drawn', apiPasses.length, { timeout: WAIT });
        const aos = await linked.$$eval('#passes tbody tr', (trs) => trs.map((tr) => tr.dataset.aos));
        assert(aos.join() === apiPasses.map((p) => p.aos).join(), 'the link shows other passes');
        assert(await linked.inputValue('#st-freq') === '437.8', 'the link lost the frequency');
        const local = (await linked.textContent('#passes tbody tr .local')).trim();
        const t = new Date(Date.parse(apiPasses[0].aos) + 7200000).toISOString();
        assert(local.includes(t.slice(11, 19)) && /GMT\+2|CEST/.test(local), `local AOS "${local}" for ${apiPasses[0].aos}`);
        return `chosen at ${lat}, ${lon}; the link ${new URL(stationUrl).search}; local AOS in Paris ${local}`;
      } finally {
        await paris.close();
      }
    });

    await check('station view at 390x844: no sideways scroll, the table, sky plot and Doppler curve inside the screen', async () => {
      await page.setViewportSize({ width: 390, height: 844 });
      await page.goto(stationUrl, { waitUntil: 'load' });
      await page.fill('#time', STATION_START.slice(0, 19));
      await page.click('#draw');
      await page.waitForFunction(() => document.getElementById('doppler').dataset.state === 'drawn'
        && document.querySelectorAll('#passes tbody tr').length > 0, null, { timeout: WAIT });
      await page.locator('.pass-views').scrollIntoViewIfNeeded();
      await page.waitForTimeout(300);
      const m = await page.evaluate(() => {
        const r = (id) => document.getElementById(id).getBoundingClientRect();
        return {
          scrollWidth: document.documentElement.scrollWidth, innerWidth: window.innerWidth,
          table: r('passes').right, tableWrap: document.querySelector('.table-wrap').scrollWidth - document.querySelector('.table-wrap').clientWidth,
          sky: r('skyplot').right, doppler: r('doppler').right,
        };
      });
      await page.screenshot({ path: path.join(ARTIFACTS, 'station-390x844.png') });
      await page.screenshot({ path: path.join(ARTIFACTS, 'station-390x844-full.png'), fullPage: true });
      assert(m.scrollWidth <= m.innerWidth, `scrollWidth ${m.scrollWidth} > innerWidth ${m.innerWidth}`);
      assert(m.tableWrap <= 0 && m.table <= m.innerWidth, `the table is wider than the screen (${m.tableWrap}px hidden)`);
      assert(m.sky <= m.innerWidth && m.doppler <= m.innerWidth, `the plots reach ${m.sky}, ${m.doppler}px`);
      return `scrollWidth ${m.scrollWidth} <= innerWidth ${m.innerWidth}`;
    });

    await check('phone layout 390x844: no horizontal overflow, controls above the map', async () => {
      await page.setViewportSize({ width: 390, height: 844 });
      await page.goto(`${BASE}/`, { waitUntil: 'load' });
      await page.waitForFunction(() => document.querySelectorAll('path.track').length > 0
        && document.querySelectorAll('#land path').length > 0, null, { timeout: WAIT });
      await page.waitForTimeout(300);
      const m = await page.evaluate(() => ({
        scrollWidth: document.documentElement.scrollWidth,
        innerWidth: window.innerWidth,
        formBottom: document.getElementById('form').getBoundingClientRect().bottom,
        mapTop: document.getElementById('map').getBoundingClientRect().top,
        mapWidth: document.getElementById('map').getBoundingClientRect().width,
      }));
      await page.screenshot({ path: path.join(ARTIFACTS, 'mobile-390x844.png') });
      await page.screenshot({ path: path.join(ARTIFACTS, 'mobile-390x844-full.png'), fullPage: true });
      assert(m.scrollWidth <= m.innerWidth, `scrollWidth ${m.scrollWidth} > innerWidth ${m.innerWidth}`);
      assert(m.formBottom <= m.mapTop, 'the controls are not above the map');
      assert(m.mapWidth <= m.innerWidth && m.mapWidth > 300, `map is ${m.mapWidth}px wide`);
      return `scrollWidth ${m.scrollWidth} <= innerWidth ${m.innerWidth}, map ${Math.round(m.mapWidth)}px wide`;
    });

    await check('no console errors, page errors or off-origin requests', async () => {
      if (incidents.length) throw new Error(incidents.map((i) => `[${i.check}] ${i.text}`).join(' | '));
      return 'none';
    });

    await context.close();
  } finally {
    await browser.close();
  }
}

try {
  await main();
} catch (err) {
  report(false, 'test run', String(err && err.message ? err.message : err).split('\n')[0]);
}
console.log(`${passed} passed, ${failed} failed`);
process.exit(failed ? 1 : 0);
