// Numbers, angles and times: rounding and clamping, longitudes into
// [-180, 180], ISO 8601 times in and out, and how the panels print values.

export const DAY_MS = 86400000;

export const clamp = (v, lo, hi) => Math.min(hi, Math.max(lo, v));
export const r3 = (v) => Math.round(v * 1000) / 1000;
export function fmt(v, digits) {
  if (v == null || !Number.isFinite(v)) return '–';
  return v.toFixed(digits);
}
export function fmtSmall(v) {
  if (v == null || !Number.isFinite(v)) return '–';
  if (v !== 0 && Math.abs(v) < 1e-3) return v.toExponential(2);
  return v.toFixed(4);
}
export function parseTime(s) {
  if (typeof s !== 'string') return NaN;
  // keep at most milliseconds: the epoch comes with microseconds
  return Date.parse(s.replace(/(\.\d{3})\d+/, '$1'));
}
export const toIso = (ms) => new Date(ms).toISOString();
export function fmtUtc(ms) {
  if (!Number.isFinite(ms)) return '–';
  return new Date(ms).toISOString().slice(0, 19).replace('T', ' ') + ' UTC';
}
export function fmtLat(v) { return Number.isFinite(v) ? `${Math.abs(v).toFixed(3)}° ${v >= 0 ? 'N' : 'S'}` : '–'; }
export function fmtLon(v) { return Number.isFinite(v) ? `${Math.abs(v).toFixed(3)}° ${v >= 0 ? 'E' : 'W'}` : '–'; }
export function fmtOffset(s) {
  const m = Math.round(s / 60);
  return `+${String(Math.floor(m / 60)).padStart(2, '0')}:${String(m % 60).padStart(2, '0')} h`;
}
export function normLon(lon) {
  let l = ((lon + 180) % 360 + 360) % 360 - 180;
  if (l === -180 && lon > 0) l = 180;
  return l;
}
