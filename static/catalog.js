// The catalog panel: many element sets, pasted or read from a local file, drawn
// as dots at one time, with the sets that failed listed under it.

import { api } from './api.js';
import { $, h } from './dom.js';
import { fmtUtc, toIso } from './format.js';
import { readTime } from './form.js';
import { clearCatalogDots, drawCatalogDots } from './map.js';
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

export function setupCatalog() {
  $('catalog-draw').addEventListener('click', plotCatalog);
  $('catalog-clear').addEventListener('click', () => {
    state.catalog = null;
    clearCatalogDots();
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
