// The requests that follow the shown time: the access area and the attitude
// for it, at most one round at a time and one every LIVE_INTERVAL_MS while the
// time moves, and answers from an older drawing or request dropped.

import { api } from './api.js';
import { toIso } from './format.js';
import { render3d } from './globe.js';
import { renderFootprint } from './map.js';
import { renderAttitude, renderAttitudeProblem, renderSatInfo } from './results.js';
import { currentTime, state } from './state.js';
import { interpolate } from './track.js';

const LIVE_INTERVAL_MS = 350; // footprint/attitude refresh while playing

async function fetchFootprint(t, gen) {
  const s = state.src;
  const res = await api('/v1/footprint', {
    tle: s.tle, model: s.model, strict: s.strict, time: toIso(t), min_elevation_deg: s.mask, earth: s.earth,
  });
  if (gen !== state.gen) return;
  if (res.ok) { renderFootprint(res.data); renderSatInfo(interpolate(state.points, currentTime())); }
}

export async function fetchAttitude(t, gen) {
  const s = state.src;
  if (!s || !state.target) return;
  const seq = ++state.attitudeSeq;
  const res = await api('/v1/attitude', {
    tle: s.tle, model: s.model, strict: s.strict, time: toIso(t),
    target: { lat_deg: state.target.lat, lon_deg: state.target.lon, alt_m: 0 },
    min_elevation_deg: s.mask, earth: s.earth,
  });
  if (gen !== state.gen || seq < state.attitudeShown) return;
  state.attitudeShown = seq;
  if (!res.ok) { state.attitude = null; renderAttitudeProblem(res.problem); render3d(); return; }
  state.attitude = { ...res.data, tMs: t };
  renderAttitude();
  render3d();
}

// Footprint (and attitude) for the shown time, at most every LIVE_INTERVAL_MS.
const live = { dirty: false, busy: false, last: 0, timer: 0 };
export function requestLive(now) {
  live.dirty = true;
  if (now) live.last = 0;
  pumpLive();
}
async function pumpLive() {
  if (live.busy || !live.dirty || !state.src) return;
  const wait = LIVE_INTERVAL_MS - (performance.now() - live.last);
  if (wait > 0) {
    if (!live.timer) live.timer = setTimeout(() => { live.timer = 0; pumpLive(); }, wait);
    return;
  }
  live.dirty = false;
  live.busy = true;
  live.last = performance.now();
  const t = currentTime();
  const gen = state.gen;
  try {
    await Promise.all([fetchFootprint(t, gen), state.target ? fetchAttitude(t, gen) : null]);
  } finally {
    live.busy = false;
  }
  if (live.dirty) pumpLive();
}
