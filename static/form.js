// The input panel: the element set, time, model, Earth and mask fields, the
// time field's automatic default, and the status line under Draw.

import { api } from './api.js';
import { $ } from './dom.js';
import { DAY_MS, parseTime } from './format.js';
import { clearProblems, showProblem } from './problems.js';
import { state } from './state.js';

const DEFAULT_TIME_WINDOW_DAYS = 30;

export function readForm() {
  const maskText = $('mask').value.trim();
  return {
    tle: $('tle').value,
    model: $('model').value,
    strict: $('strict').checked,
    earth: $('earth').value,
    mask: maskText === '' ? 0 : Number(maskText),
  };
}

function timeFieldValue(ms) { return new Date(ms).toISOString().slice(0, 19); }

function setTimeField(ms) {
  state.timeExact = ms;
  $('time').value = timeFieldValue(ms);
}

export function readTime() {
  const v = $('time').value;
  if (!v) return NaN;
  if (state.timeExact != null && v === timeFieldValue(state.timeExact)) return state.timeExact;
  return Date.parse(v + 'Z');
}

function setTimeNote(text) { $('time-note').textContent = text || ''; }

// The default time: now, or the element set's epoch when now is far from it.
export function applyDefaultTime(epochIso) {
  const epoch = parseTime(epochIso);
  const now = Date.now();
  if (!Number.isFinite(epoch)) { setTimeField(now); setTimeNote(''); return; }
  const days = (now - epoch) / DAY_MS;
  if (Math.abs(days) > DEFAULT_TIME_WINDOW_DAYS) {
    setTimeField(epoch);
    const n = Math.round(Math.abs(days));
    setTimeNote(`time set to the element set's epoch (now is ${n} day${n === 1 ? '' : 's'} ${days > 0 ? 'later' : 'earlier'})`);
  } else {
    setTimeField(now);
    setTimeNote('time set to now');
  }
}

export function setStatus(text) { $('status').textContent = text || ''; }

// draw runs on Draw and on Ctrl/Cmd+Enter in the element set.
export function setupForm(draw) {
  $('form').addEventListener('submit', (e) => { e.preventDefault(); draw(); });
  $('time').addEventListener('input', () => { state.timeAuto = false; state.timeExact = null; setTimeNote(''); });
  $('time-now').addEventListener('click', () => { state.timeAuto = false; setTimeField(Date.now()); setTimeNote('time set to now'); });
  $('time-epoch').addEventListener('click', async () => {
    const res = await api('/v1/elements', { tle: $('tle').value, model: $('model').value, strict: $('strict').checked });
    if (!res.ok) { clearProblems(); showProblem(res.problem); return; }
    state.timeAuto = false;
    setTimeField(parseTime(res.data.epoch));
    setTimeNote("time set to the element set's epoch");
  });
  // Ctrl/Cmd+Enter in the element set draws it
  $('tle').addEventListener('keydown', (e) => {
    if (e.key === 'Enter' && (e.ctrlKey || e.metaKey)) { e.preventDefault(); draw(); }
  });
}
