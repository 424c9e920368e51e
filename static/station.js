// The ground station: where it is (typed, or a point chosen on the map, kept in
// the URL so that a link reproduces the view, and in local storage), its next
// passes in a table, the selected pass's sky plot and Doppler curve, the
// countdown to the next AOS and the look angles at the shown time, and the
// station with its visibility circles on the map.

import { api } from './api.js';
import { $, h } from './dom.js';
import { clamp, fmt, fmtLat, fmtLon, fmtUtc, normLon, parseTime, toIso } from './format.js';
import { placeStation, renderStationCircles } from './map.js';
import { drawDoppler, drawRotator, drawSkyPlot, placeDopplerNow, placeSkyNow, skyDirectionAt } from './skyplot.js';
import { currentTime, state } from './state.js';
import { interpolate } from './track.js';

const STORAGE_KEY = 'satrack.station';
const DEFAULT_HOURS = 48;
const MAX_HOURS = 336; // the API's 14-day pass window
// A selected pass's track: about this many look angles from AOS to LOS, at
// least a second apart.
const TRACK_SAMPLES = 240;
// The table asks for tracking tables only for each pass's fastest azimuth turn,
// which the API refines whatever the step: a coarse step keeps the answer small.
// The selected pass's plots want about TRACK_SAMPLES samples however long it
// is, which no one step gives every pass; they ask /v1/ephemeris for them.
const TABLE_TRACK_STEP_S = 60;
const EARTH_RADIUS_KM = 6378.137;

// ---- where the station is: the URL, local storage and the form ----

// The URL's station: ?lat=…&lon=…[&alt=…][&mhz=…][&hours=…][&horizon=az:el,…][&rotator=min,max,el].
function fromUrl() {
  const q = new URLSearchParams(location.search);
  if (!q.has('lat') || !q.has('lon')) return null;
  return {
    lat: q.get('lat'), lon: q.get('lon'), alt: q.get('alt') || '0', freqMhz: q.get('mhz') || '', hours: q.get('hours') || '',
    horizonText: (q.get('horizon') || '').split(',').filter(Boolean).map((p) => p.replace(':', ' ')).join('\n'),
    rotatorValue: q.get('rotator') || '',
  };
}

// The horizon mask's text: a point a line, as typed.
const horizonText = (points) => (points || []).map(([az, el]) => `${az} ${el}`).join('\n');

function fromStorage() {
  try {
    const v = JSON.parse(localStorage.getItem(STORAGE_KEY) || 'null');
    return v && typeof v === 'object' ? v : null;
  } catch (_) {
    return null; // storage disabled or a value the page did not write
  }
}

function remember(st) {
  const u = new URL(location.href);
  for (const k of ['lat', 'lon', 'alt', 'mhz', 'hours', 'horizon', 'rotator']) u.searchParams.delete(k);
  if (st) {
    u.searchParams.set('lat', String(st.lat));
    u.searchParams.set('lon', String(st.lon));
    u.searchParams.set('alt', String(st.alt));
    if (st.freqMhz) u.searchParams.set('mhz', String(st.freqMhz));
    if (st.hours !== DEFAULT_HOURS) u.searchParams.set('hours', String(st.hours));
    if (st.horizon) u.searchParams.set('horizon', st.horizon.map(([az, el]) => `${az}:${el}`).join(','));
    if (st.rotatorValue) u.searchParams.set('rotator', st.rotatorValue);
  }
  history.replaceState(history.state, '', u);
  try {
    if (st) localStorage.setItem(STORAGE_KEY, JSON.stringify(st));
    else localStorage.removeItem(STORAGE_KEY);
  } catch (_) { /* storage disabled: the URL still holds the station */ }
}

function fillForm(v) {
  $('st-lat').value = v.lat ?? '';
  $('st-lon').value = v.lon ?? '';
  $('st-alt').value = v.alt ?? '0';
  $('st-freq').value = v.freqMhz ?? '';
  $('st-hours').value = v.hours || String(DEFAULT_HOURS);
  $('st-horizon').value = v.horizonText ?? horizonText(v.horizon);
  $('st-rotator').value = v.rotatorValue || '';
}

const FIELDS = ['st-lat', 'st-lon', 'st-alt', 'st-freq', 'st-hours', 'st-horizon'];

// The horizon mask typed: null when empty, the points, or a message.
function readHorizon() {
  const lines = $('st-horizon').value.split('\n').map((l) => l.trim()).filter(Boolean);
  if (!lines.length) return { points: null };
  const points = [];
  for (const line of lines) {
    const parts = line.split(/[\s,;]+/).map(Number);
    if (parts.length !== 2 || !parts.every(Number.isFinite)) return { error: `Horizon mask: "${line}" is not an azimuth and an elevation.` };
    const [az, el] = parts;
    if (!(az >= 0 && az < 360) || !(el >= -5 && el <= 90)) {
      return { error: `Horizon mask: "${line}": azimuths from 0 to under 360°, elevations from −5 to 90°.` };
    }
    if (points.some((p) => p[0] === az)) return { error: `Horizon mask: azimuth ${az}° is given twice.` };
    points.push([az, el]);
  }
  if (points.length < 2 || points.length > 3600) return { error: 'Horizon mask: give 2 to 3600 points, or none.' };
  return { points };
}

// The rotator chosen: its value ("min,max,el") and ranges, or none.
function readRotator() {
  const value = $('st-rotator').value;
  if (!value) return { value: '', ranges: null };
  const [a0, a1, e1] = value.split(',').map(Number);
  return { value, ranges: { az: [a0, a1], el: [0, e1] } };
}

function stationError(message, id) {
  const box = $('st-error');
  box.replaceChildren(h('div', { class: 'title', text: 'Ground station' }), h('div', { class: 'detail', text: message }));
  box.hidden = false;
  if (id) $(id).setAttribute('aria-invalid', 'true');
  return null;
}

function clearStationError() {
  $('st-error').hidden = true;
  $('st-error').replaceChildren();
  for (const id of FIELDS) $(id).removeAttribute('aria-invalid');
}

// The form's station, or null after showing what is wrong with it.
function readStationForm() {
  clearStationError();
  const num = (id) => { const t = $(id).value.trim(); return t === '' ? NaN : Number(t); };
  const lat = num('st-lat');
  const lon = num('st-lon');
  const altText = $('st-alt').value.trim();
  const alt = altText === '' ? 0 : Number(altText);
  const freqText = $('st-freq').value.trim();
  const freqMhz = freqText === '' ? null : Number(freqText);
  const hoursText = $('st-hours').value.trim();
  const hours = hoursText === '' ? DEFAULT_HOURS : Number(hoursText);
  if (!(lat >= -90 && lat <= 90)) return stationError('Latitude: enter degrees from −90 (south) to 90 (north).', 'st-lat');
  if (!(lon >= -180 && lon <= 360)) return stationError('Longitude: enter degrees from −180 to 360 (east positive).', 'st-lon');
  if (!(alt >= -1000 && alt <= 100000)) return stationError('Height: enter metres from −1000 to 100000.', 'st-alt');
  if (freqMhz != null && !(freqMhz > 0 && Number.isFinite(freqMhz))) {
    return stationError('Downlink: enter a frequency in MHz above 0, or leave it empty.', 'st-freq');
  }
  if (!(hours > 0 && hours <= MAX_HOURS)) return stationError(`Passes over the next: enter hours from 1 to ${MAX_HOURS}.`, 'st-hours');
  const horizon = readHorizon();
  if (horizon.error) return stationError(horizon.error, 'st-horizon');
  const rotator = readRotator();
  // east longitudes past 180 as the map shows them; the others as typed
  return {
    lat, lon: lon >= 180 ? normLon(lon) : lon, alt, freqMhz, hours,
    horizon: horizon.points, rotatorValue: rotator.value, rotator: rotator.ranges,
  };
}

function setStation(st) {
  state.station = st;
  state.passes = [];
  state.selected = -1;
  state.passTrack = null;
  state.rotatorTrack = null;
  setSkyPicking(false);
  state.stationLive = null;
  remember(st);
  placeStation(st);
  $('passes-card').hidden = !st;
  $('st-status').textContent = st ? `Station at ${fmtLat(st.lat)}, ${fmtLon(st.lon)}, ${fmt(st.alt, 0)} m.` : '';
  renderTable();
  updateStationView();
  if (st) refreshPasses();
}

function setPicking(on) {
  state.picking = on;
  const b = $('st-pick');
  b.setAttribute('aria-pressed', on ? 'true' : 'false');
  b.textContent = on ? 'click the map… (Esc cancels)' : 'choose on the map';
  $('map').classList.toggle('picking', on);
}

// Clicks on the sky plot add horizon mask points while this is on.
let skyPicking = false;

function setSkyPicking(on) {
  skyPicking = on;
  const b = $('st-horizon-pick');
  b.setAttribute('aria-pressed', on ? 'true' : 'false');
  b.textContent = on ? 'click the sky plot… (click here to stop)' : 'add points on the sky plot';
  $('skyplot').classList.toggle('picking', on);
}

/** Whether the next map click sets the station. */
export const stationPicking = () => state.picking;

/** A map click while picking: the station moves there, its height kept. */
export function setStationFromMap(lat, lon) {
  setPicking(false);
  $('st-lat').value = String(Math.round(lat * 1e4) / 1e4);
  $('st-lon').value = String(Math.round(lon * 1e4) / 1e4);
  const st = readStationForm();
  if (st) setStation(st);
}

export function setupStation() {
  const saved = fromUrl() || fromStorage();
  if (saved) fillForm(saved);
  $('station-form').addEventListener('submit', (e) => {
    e.preventDefault();
    const st = readStationForm();
    if (st) setStation(st);
  });
  $('st-pick').addEventListener('click', () => setPicking(!state.picking));
  $('st-horizon-pick').addEventListener('click', () => setSkyPicking(!skyPicking));
  $('skyplot').addEventListener('click', (e) => {
    if (!skyPicking) return;
    const d = skyDirectionAt(e.clientX, e.clientY);
    if (!d) return;
    const box = $('st-horizon');
    const line = `${Math.round(d.az * 10) / 10} ${Math.round(d.el * 10) / 10}`;
    box.value = box.value.trim() ? `${box.value.trim()}\n${line}` : line;
    redrawSkyPlot();
  });
  $('st-clear').addEventListener('click', () => {
    setPicking(false);
    clearStationError();
    fillForm({ alt: '0' });
    setStation(null);
  });
  document.addEventListener('keydown', (e) => { if (e.key === 'Escape' && state.picking) setPicking(false); });
  if (saved) {
    const st = readStationForm();
    if (st) {
      state.station = st;
      remember(st); // a station from local storage goes into the URL too
      placeStation(st);
      $('passes-card').hidden = false;
    }
  }
}

// ---- the passes ----

function linkBase() {
  const s = state.src;
  const st = state.station;
  return {
    tle: s.tle, model: s.model, strict: s.strict, earth: s.earth,
    observer: { lat_deg: st.lat, lon_deg: st.lon, alt_m: st.alt },
  };
}

// A pass search's body: the station with its horizon mask (and, asked for, its rotator).
function passBase(withRotator) {
  const base = linkBase();
  const st = state.station;
  if (st.horizon) base.observer.horizon = st.horizon;
  if (withRotator && st.rotator) {
    base.observer.rotator = { azimuth_range_deg: st.rotator.az, elevation_range_deg: st.rotator.el };
  }
  return base;
}

// The sky plot of the selected pass as it stands, with the horizon mask being typed.
function redrawSkyPlot() {
  const p = state.passes[state.selected] || null;
  const track = state.passTrack && state.passTrack.index === state.selected ? state.passTrack.points : null;
  const typed = readHorizon();
  const horizon = typed.error ? (state.station && state.station.horizon) : typed.points;
  const rot = state.rotatorTrack && state.rotatorTrack.index === state.selected ? state.rotatorTrack : null;
  drawSkyPlot(p, track, state.src ? state.src.mask : 0, horizon, rot && { mode: rot.rotator.mode, points: rot.points.map((q) => ({ az: q.raz, el: q.rel })) });
}

/** The station's passes from the drawing's time, asked again on every Draw. */
export async function refreshPasses() {
  const st = state.station;
  if (!st || !state.src || state.t0 == null) return;
  const seq = ++state.passesSeq;
  const note = $('passes-note');
  note.textContent = 'Searching for passes…';
  const res = await api('/v1/passes', {
    ...passBase(false), start: toIso(state.t0), duration_s: st.hours * 3600, min_elevation_deg: state.src.mask,
    track_step_s: TABLE_TRACK_STEP_S,
  });
  if (seq !== state.passesSeq) return;
  if (!res.ok) {
    state.passes = [];
    renderTable();
    selectPass(-1);
    note.textContent = `No passes: ${res.problem.detail || res.problem.title}`;
    return;
  }
  // the coarse tables have served their purpose (the azimuth rate): not kept
  state.passes = res.data.passes.map(({ track: _coarse, ...p }) => ({
    ...p, aosMs: parseTime(p.aos), tcaMs: parseTime(p.tca), losMs: parseTime(p.los),
  }));
  const table = $('passes');
  table.dataset.start = res.data.start;
  table.dataset.stop = res.data.stop;
  const n = state.passes.length;
  note.textContent = `${n} pass${n === 1 ? '' : 'es'} above ${fmt(res.data.min_elevation_deg, 1)}° from ${fmtUtc(parseTime(res.data.start))} `
    + `to ${fmtUtc(parseTime(res.data.stop))}.`;
  renderTable();
  selectPass(n ? 0 : -1);
  fetchStationLive(currentTime(), state.gen);
}

const localFmt = new Intl.DateTimeFormat(undefined, {
  month: '2-digit', day: '2-digit', hour: '2-digit', minute: '2-digit', second: '2-digit', hourCycle: 'h23', timeZoneName: 'short',
});

// A time cell: UTC first (with the date when `withDate`), the local time under it.
function timeCell(iso, ms, withDate) {
  const utc = new Date(ms).toISOString();
  const shown = withDate ? `${utc.slice(0, 10)} ${utc.slice(11, 19)}` : utc.slice(11, 19);
  return h('td', null,
    h('time', { datetime: iso, class: 'utc', text: `${shown} UTC` }),
    h('span', { class: 'local', text: localFmt.format(ms) }));
}

function fmtDuration(s) {
  if (!Number.isFinite(s)) return '–';
  const m = Math.floor(s / 60);
  const hh = Math.floor(m / 60);
  const ss = String(Math.round(s - 60 * m)).padStart(2, '0');
  return hh ? `${hh} h ${String(m % 60).padStart(2, '0')} min` : `${m} min ${ss} s`;
}

const hms = (iso) => new Date(parseTime(iso)).toISOString().slice(11, 19);

function visibilityCell(v) {
  const td = h('td', { class: 'vis' });
  if (!v) { td.textContent = '–'; return td; }
  td.append(h('span', { class: `vis-type vis-${v.type}`, text: v.type }));
  for (const w of v.windows || []) {
    const mag = w.brightest_magnitude != null ? `, mag ${fmt(w.brightest_magnitude, 1)}` : '';
    td.append(h('span', {
      class: 'vis-window',
      text: `seen ${hms(w.start)}–${hms(w.end)} UTC, highest ${fmt(w.highest_elevation_deg, 0)}°${mag}`,
    }));
  }
  return td;
}

const COLUMNS = ['Pass', 'AOS', 'TCA', 'LOS', 'Max el (°)', 'Max az rate (°/s)', 'Duration', 'Visibility'];

function renderTable() {
  const body = $('passes').tBodies[0];
  const frag = document.createDocumentFragment();
  state.passes.forEach((p, i) => {
    const button = h('button', {
      type: 'button', class: 'small pass-pick', 'aria-label': `Show pass ${i + 1} in the sky plot`,
    });
    button.addEventListener('click', () => selectPass(i));
    const row = h('tr', { 'data-index': String(i) },
      h('td', null, button),
      timeCell(p.aos, p.aosMs, true),
      timeCell(p.tca, p.tcaMs, false),
      timeCell(p.los, p.losMs, false),
      h('td', { class: 'num', text: fmt(p.max_elevation_deg, 1) }),
      h('td', { class: 'num', text: fmt(p.max_azimuth_rate_deg_s, 2) }),
      h('td', { class: 'num', text: fmtDuration(p.duration_s) }),
      visibilityCell(p.visibility));
    // the column names again, which a narrow screen shows in each cell
    [...row.cells].forEach((td, k) => td.setAttribute('data-label', COLUMNS[k]));
    row.dataset.aos = p.aos;
    row.dataset.tca = p.tca;
    row.dataset.los = p.los;
    row.dataset.maxElevationDeg = String(p.max_elevation_deg);
    row.dataset.maxAzimuthRateDegS = String(p.max_azimuth_rate_deg_s);
    frag.append(row);
  });
  body.replaceChildren(frag);
  markSelected();
}

// The selected row: a pressed button with a mark, not only a colour; the
// rows stay, so the keyboard focus stays on the button pressed.
function markSelected() {
  for (const row of $('passes').tBodies[0].rows) {
    const i = Number(row.dataset.index);
    const on = i === state.selected;
    row.classList.toggle('selected', on);
    const b = row.querySelector('button');
    b.setAttribute('aria-pressed', on ? 'true' : 'false');
    b.textContent = `${on ? '▶ ' : ''}${i + 1}`;
  }
}

// The look angles of an /v1/ephemeris point, with the Doppler fields the API
// adds when asked with a frequency.
function lookOf(p) {
  return {
    t: parseTime(p.time), az: p.azimuth_deg, el: p.elevation_deg, range: p.range_km, rr: p.range_rate_km_s,
    shift: p.doppler_shift_hz, received: p.received_frequency_hz,
  };
}

function withFrequency(body) {
  const f = state.station.freqMhz;
  return f ? { ...body, frequency_hz: f * 1e6 } : body;
}

/** Selects pass `i` (−1: none) and asks for its look angles from AOS to LOS. */
export async function selectPass(i) {
  state.selected = i;
  state.passTrack = null;
  state.rotatorTrack = null;
  markSelected();
  const p = state.passes[i];
  redrawSkyPlot();
  drawDoppler(p || null, null, state.station && state.station.freqMhz);
  drawRotator(p || null, null, null, state.station && state.station.rotator);
  updateStationView();
  if (!p) return;
  if (state.station.rotator) fetchRotator(i, p);
  // AOS and LOS as the pass gives them, and an even grid between.
  const step = Math.max(1000, (p.losMs - p.aosMs) / TRACK_SAMPLES);
  const times = [p.aos];
  for (let t = p.aosMs + step; t < p.losMs - step / 2; t += step) times.push(toIso(t));
  times.push(p.los);
  const seq = ++state.trackSeq;
  const res = await api('/v1/ephemeris', withFrequency({ ...linkBase(), times }));
  if (seq !== state.trackSeq) return;
  if (!res.ok) {
    $('passes-note').textContent = `No track for pass ${i + 1}: ${res.problem.detail || res.problem.title}`;
    return;
  }
  const track = res.data.points.map(lookOf);
  state.passTrack = { index: i, points: track };
  redrawSkyPlot();
  drawDoppler(p, track, state.station.freqMhz);
  updateStationView();
}

/**
 * The rotator's commands through pass `i` (`p`): the pass searched again
 * over its own span with the station's rotator, at about TRACK_SAMPLES
 * samples (the rotator starting from rest, its wrap the least).
 */
async function fetchRotator(i, p) {
  const seq = ++rotatorSeq;
  const step = Math.max(1, (p.losMs - p.aosMs) / 1000 / TRACK_SAMPLES);
  const res = await api('/v1/passes', {
    ...passBase(true), start: toIso(p.aosMs - 30000), duration_s: (p.losMs - p.aosMs) / 1000 + 60,
    min_elevation_deg: state.src.mask, track_step_s: step,
  });
  if (seq !== rotatorSeq || state.selected !== i) return;
  const found = res.ok && res.data.passes.find((q) => Math.abs(parseTime(q.aos) - p.aosMs) < 1000);
  if (!found) {
    $('rotator-caption').textContent = `No rotator commands for pass ${i + 1}${res.ok ? '' : `: ${res.problem.detail || res.problem.title}`}`;
    return;
  }
  const points = found.track.map((q) => ({ t: parseTime(q.time), raz: q.rotator_azimuth_deg, rel: q.rotator_elevation_deg }));
  state.rotatorTrack = { index: i, rotator: found.rotator, points };
  drawRotator(p, points, found.rotator, state.station.rotator);
  redrawSkyPlot();
}

let rotatorSeq = 0;

// ---- the shown time ----

let liveSeq = 0;

/** The look angles (and Doppler) at the shown time, asked by live.js's pump. */
export async function fetchStationLive(t, gen) {
  if (!state.station || !state.src) return;
  const seq = ++liveSeq;
  const res = await api('/v1/ephemeris', withFrequency({ ...linkBase(), times: [toIso(t)] }));
  if (gen !== state.gen || seq !== liveSeq || !state.station) return;
  state.stationLive = res.ok && res.data.points.length ? lookOf(res.data.points[0]) : null;
  renderLive();
}

function renderLive() {
  const dl = $('st-live');
  const l = state.stationLive;
  if (!state.station || !l) { dl.replaceChildren(); return; }
  const up = state.src && l.el >= state.src.mask;
  const rows = [
    ['Look angles at', fmtUtc(l.t)],
    ['Azimuth / elevation (deg)', `${fmt(l.az, 2)} / ${fmt(l.el, 2)} (${up ? 'in view' : 'below the mask'})`],
    ['Range (km)', fmt(l.range, 1)],
    ['Range rate (km/s)', `${fmt(l.rr, 3)} (${l.rr < 0 ? 'approaching' : 'receding'})`],
  ];
  if (Number.isFinite(l.shift)) {
    rows.push(['Doppler shift (kHz)', `${l.shift > 0 ? '+' : ''}${fmt(l.shift / 1000, 3)}`]);
    rows.push(['Received (MHz)', fmt(l.received / 1e6, 6)]);
  }
  dl.replaceChildren();
  for (const [k, v] of rows) dl.append(h('dt', { text: k }), h('dd', { text: v }));
}

function fmtCountdown(ms) {
  const s = Math.max(0, Math.round(ms / 1000));
  const hh = Math.floor(s / 3600);
  const mm = String(Math.floor((s % 3600) / 60)).padStart(2, '0');
  const ss = String(s % 60).padStart(2, '0');
  return hh ? `${hh} h ${mm} min ${ss} s` : `${mm} min ${ss} s`;
}

function renderCountdown(t) {
  const box = $('st-countdown');
  if (!state.station || !Number.isFinite(t)) { box.textContent = ''; return; }
  const i = state.passes.findIndex((p) => p.losMs > t);
  const p = state.passes[i];
  if (!p) {
    box.textContent = state.passes.length ? 'No more passes in the searched window.' : '';
    delete box.dataset.pass;
    return;
  }
  box.dataset.pass = String(i);
  box.textContent = p.aosMs <= t
    ? `Pass ${i + 1} in progress: LOS in ${fmtCountdown(p.losMs - t)} (at ${fmtUtc(p.losMs)}).`
    : `Next AOS (pass ${i + 1}) in ${fmtCountdown(p.aosMs - t)}, at ${fmtUtc(p.aosMs)}.`;
}

// Look angles between a track's samples, for the sky plot's marker.
function lookAt(points, t) {
  if (!points || points.length < 2 || t < points[0].t || t > points[points.length - 1].t) return null;
  let k = 1;
  while (k < points.length - 1 && points[k].t < t) k++;
  const a = points[k - 1], b = points[k];
  const f = b.t > a.t ? (t - a.t) / (b.t - a.t) : 0;
  let daz = b.az - a.az;
  if (daz > 180) daz -= 360;
  if (daz < -180) daz += 360;
  return { az: a.az + f * daz, el: a.el + f * (b.el - a.el) };
}

// The circle of the sub-satellite points from which a satellite at `altKm`
// is seen from the station at `elevation` degrees or higher. It is computed
// here, not asked of /v1/footprint, because it changes with the altitude at
// every frame: on a sphere of radius R the Earth central angle is
// λ = acos(R cos ε / (R + h)) − ε (the footprint's own geometry, seen from the
// other end), drawn as a small circle round the station. The sphere is within
// a fraction of a degree of the WGS84 footprint, enough for a map.
function visibilityRing(st, altKm, elevation) {
  const eps = (elevation * Math.PI) / 180;
  const lam = Math.acos((EARTH_RADIUS_KM * Math.cos(eps)) / (EARTH_RADIUS_KM + altKm)) - eps;
  if (!(lam > 0)) return null;
  const phi0 = (st.lat * Math.PI) / 180;
  const ring = [];
  for (let k = 0; k <= 180; k++) {
    const th = (k * 2 * Math.PI) / 180;
    const sinPhi = Math.sin(phi0) * Math.cos(lam) + Math.cos(phi0) * Math.sin(lam) * Math.cos(th);
    const phi = Math.asin(clamp(sinPhi, -1, 1));
    const dlon = Math.atan2(Math.sin(th) * Math.sin(lam) * Math.cos(phi0), Math.cos(lam) - Math.sin(phi0) * sinPhi);
    ring.push([st.lon + (dlon * 180) / Math.PI, (phi * 180) / Math.PI]);
  }
  return ring;
}

/** Follows the shown time: countdown, circles, the sky plot's and the Doppler chart's markers. */
export function updateStationView() {
  const t = currentTime();
  const st = state.station;
  renderCountdown(t);
  renderLive();
  const pos = st && interpolate(state.points, t);
  const circles = [];
  if (pos && Number.isFinite(pos.alt)) {
    const mask = state.src ? state.src.mask : 0;
    for (const elevation of mask > 0 ? [0, mask] : [0]) {
      const ring = visibilityRing(st, pos.alt, elevation);
      if (ring) circles.push({ elevation, ring });
    }
  }
  renderStationCircles(circles);
  const track = state.passTrack && state.passTrack.index === state.selected ? state.passTrack.points : null;
  placeSkyNow(lookAt(track, t));
  placeDopplerNow(t);
}
