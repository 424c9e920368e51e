// The ground track's samples: read from the API's point features, and the
// sub-satellite point between them at any time.

import { normLon, parseTime } from './format.js';

export function parseTrackPoints(fc) {
  const pts = [];
  for (const f of fc.features || []) {
    if (!f.geometry || f.geometry.type !== 'Point' || !f.properties || !f.properties.time) continue;
    const [lon, lat] = f.geometry.coordinates;
    const t = parseTime(f.properties.time);
    if (Number.isFinite(t)) pts.push({ t, lon, lat, alt: f.properties.alt_km });
  }
  pts.sort((a, b) => a.t - b.t);
  return pts;
}

// Sub-satellite point at time t, linear between the samples p (sorted by time).
export function interpolate(p, t) {
  if (!p.length) return null;
  if (t <= p[0].t) return { ...p[0] };
  if (t >= p[p.length - 1].t) return { ...p[p.length - 1] };
  let lo = 0, hi = p.length - 1;
  while (hi - lo > 1) {
    const mid = (lo + hi) >> 1;
    if (p[mid].t <= t) lo = mid; else hi = mid;
  }
  const a = p[lo], b = p[hi];
  const f = (t - a.t) / (b.t - a.t);
  let dlon = b.lon - a.lon;
  if (dlon > 180) dlon -= 360;
  if (dlon < -180) dlon += 360;
  return {
    t,
    lon: normLon(a.lon + f * dlon),
    lat: a.lat + f * (b.lat - a.lat),
    alt: a.alt + f * (b.alt - a.alt),
  };
}
