// The catalog panel: many element sets, pasted or read from a local file, drawn
// as dots at one time, with the sets that failed listed under it; and the
// selected satellite's close approaches against it, each drawn on the map.

import { api } from './api.js';
import { $, h } from './dom.js';
import { fmtUtc, toIso } from './format.js';
import { readForm, readTime } from './form.js';
import { clearCatalogDots, drawCatalogDots, renderApproachTracks } from './map.js';
import { state } from './state.js';

// The catalog's positions at the drawing's time (or the time field's, or now).
export async function plotCatalog() {
  const text = $('catalog').value;
  const status = $('catalog-status');
  const errList = $('catalog-errors');
  if (!text.trim()) { status.textContent = 'Paste or load a catalog first.'; return; }
  let t = state.t0;
  if (t == null) t = readTime();
  if (!Number.isFinite(t)) t = Date.now();
  status.textContent = 'Computing positions…';
  delete status.dataset.count;
  delete status.dataset.errors;
  errList.replaceChildren();
  const res = await api('/v1/positions', { tle: text, time: toIso(t) });
  if (!res.ok) {
    status.textContent = res.status === 404
      ? 'This server has no catalog endpoint (/v1/positions answered 404).'
      : `${res.problem.title}: ${res.problem.detail}`;
    return;
  }
  state.catalog = res.data;
  const count = drawCatalogDots(res.data.features || []);
  const errors = Array.isArray(res.data.errors) ? res.data.errors : [];
  status.dataset.count = String(count);
  status.dataset.errors = String(errors.length);
  status.textContent = `${count} satellite${count === 1 ? '' : 's'} at ${fmtUtc(t)}; ${errors.length} error${errors.length === 1 ? '' : 's'}.`;
  const max = 50;
  for (const e of errors.slice(0, max)) {
    const where = [e.index != null ? `set ${e.index + 1}` : null, e.line != null ? `line ${e.line}` : null].filter(Boolean).join(', ');
    errList.append(h('li', { text: `${where ? where + ': ' : ''}${e.reason || e.message || 'invalid'}` }));
  }
  if (errors.length > max) errList.append(h('li', { text: `… and ${errors.length - max} more` }));
}

// The NORAD number of a TLE's line 1 ("1 25544U …"), or null.
function noradOf(line) {
  const m = /^1 ([0-9A-Z]{5})/.exec(line || '');
  return m ? m[1].replace(/^0+(?=\d)/, '') : null;
}

// The set of `text` (its name line, if any, and its two lines) whose NORAD
// number is `id`, or null.
function setOf(text, id) {
  const lines = text.split(/\r?\n/).map((l) => l.replace(/\s+$/, ''));
  for (let i = 0; i + 1 < lines.length; i++) {
    if (noradOf(lines[i]) === String(id) && lines[i + 1].startsWith('2 ')) {
      const name = i > 0 && !/^[12] /.test(lines[i - 1]) && lines[i - 1].trim() ? lines[i - 1] + '\n' : '';
      return `${name}${lines[i]}\n${lines[i + 1]}`;
    }
  }
  return null;
}

// The selected satellite's close approaches (within 5 km, 24 h from the
// time) against the catalog: POST /v1/conjunctions with it as the primary.
export async function findApproaches() {
  const text = $('catalog').value;
  const status = $('approaches-status');
  const list = $('approaches');
  list.replaceChildren();
  renderApproachTracks(null, null);
  delete status.dataset.count;
  const selected = readForm().tle.trim();
  const first = selected.split(/\r?\n/).find((l) => l.startsWith('1 '));
  const id = noradOf(first);
  if (!text.trim() || !id) { status.textContent = 'Load a catalog, and a satellite (a TLE) above.'; return; }
  let t = readTime();
  if (!Number.isFinite(t)) t = Date.now();
  const tle = setOf(text, id) ? text : `${text.replace(/\s+$/, '')}\n${selected}`;
  status.textContent = 'Screening…';
  const res = await api('/v1/conjunctions', { tle, start: toIso(t), primaries: [Number(id)] });
  if (!res.ok) {
    status.textContent = `${res.problem.title}: ${res.problem.detail}`;
    return;
  }
  const found = res.data.conjunctions || [];
  status.dataset.count = String(found.length);
  status.textContent = `${found.length} close approach${found.length === 1 ? '' : 'es'} within ${res.data.threshold_km} km of NORAD ${id} in 24 h from ${fmtUtc(t)}.`;
  for (const c of found.slice(0, 200)) {
    const other = c.secondary;
    const label = `${fmtUtc(Date.parse(c.tca))}: ${c.miss_distance_km.toFixed(3)} km from ${other.name || 'NORAD ' + other.norad_id} (${other.norad_id}), ${c.relative_speed_km_s.toFixed(2)} km/s`;
    const button = h('button', { type: 'button', text: label });
    button.dataset.miss = String(c.miss_distance_km);
    button.addEventListener('click', () => showApproach(c, selected, setOf(tle, other.norad_id), button));
    list.append(h('li', {}, button));
  }
}

// Both objects' tracks 10 minutes either side of the approach's TCA.
async function showApproach(c, primaryTle, secondaryTle, button) {
  for (const b of $('approaches').querySelectorAll('button')) b.setAttribute('aria-pressed', String(b === button));
  const start = toIso(Date.parse(c.tca) - 600_000);
  const track = (tle) => (tle ? api('/v1/ground-track', { tle, strict: false, start, duration_s: 1200, step_s: 20 }) : null);
  const [a, b] = await Promise.all([track(primaryTle), track(secondaryTle)]);
  renderApproachTracks(a && a.ok ? a.data : null, b && b.ok ? b.data : null);
  const drawn = $('approach-tracks').children.length;
  $('approaches-status').dataset.tracks = String(drawn);
}

export function setupCatalog() {
  $('approaches-find').addEventListener('click', findApproaches);
  $('catalog-draw').addEventListener('click', plotCatalog);
  $('catalog-clear').addEventListener('click', () => {
    state.catalog = null;
    clearCatalogDots();
    renderApproachTracks(null, null);
    $('approaches').replaceChildren();
    $('approaches-status').textContent = '';
    $('catalog-errors').replaceChildren();
    const status = $('catalog-status');
    status.textContent = '';
    delete status.dataset.count;
    delete status.dataset.errors;
  });
  $('catalog-file').addEventListener('change', (e) => {
    const file = e.target.files && e.target.files[0];
    if (!file) return;
    const reader = new FileReader();
    reader.onload = () => { $('catalog').value = String(reader.result || ''); plotCatalog(); };
    reader.onerror = () => { $('catalog-status').textContent = `Could not read ${file.name}.`; };
    reader.readAsText(file);
  });
}
