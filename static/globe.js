// The 3-D view (View_Orbit): the Earth with its land and graticule turning by
// GMST, the orbit in TEME, the equatorial reference circle and, once a target is
// solved, the body axes and the line to it, drawn on a canvas by a hand-written
// orthographic projection; dragged to rotate, wheeled to zoom.

import { $ } from './dom.js';
import { clamp, DAY_MS, fmt, fmtUtc } from './format.js';
import { currentTime, state } from './state.js';
import { interpolate } from './track.js';

const WGS84_A = 6378.137;
const WGS84_F = 1 / 298.257223563;
const WGS84_E2 = WGS84_F * (2 - WGS84_F);
const SIDEREAL_DEG_PER_DAY = 360.98564736629;
const RAD = Math.PI / 180;

const canvas = $('view3d');
const cam = { az: 35 * RAD, el: 28 * RAD, zoom: 1 };
let land3d = null; // Earth-fixed unit vectors of the land rings

function unitFromLatLon(lat, lon) {
  const cl = Math.cos(lat * RAD);
  return [cl * Math.cos(lon * RAD), cl * Math.sin(lon * RAD), Math.sin(lat * RAD)];
}

// Earth-fixed unit vectors of the graticule; main: meridian 0 and the equator.
const grid3d = (() => {
  const grid = [];
  for (let lon = -180; lon < 180; lon += 30) {
    const line = [];
    for (let lat = -90; lat <= 90; lat += 5) line.push(unitFromLatLon(lat, lon));
    grid.push({ pts: line, main: lon === 0 });
  }
  for (let lat = -60; lat <= 60; lat += 30) {
    const line = [];
    for (let lon = -180; lon <= 180; lon += 5) line.push(unitFromLatLon(lat, lon));
    grid.push({ pts: line, main: lat === 0 });
  }
  return grid;
})();

// The land's rings, arrays of [lon, lat], to draw on the Earth.
export function setLand(rings) {
  land3d = rings.map((ring) => ring.map((c) => unitFromLatLon(c[1], c[0])));
  render3d();
}

// geodetic (or spherical) lat/lon/alt -> Earth-fixed km
function ecef(lat, lon, altKm, earth) {
  const e2 = earth === 'sphere' ? 0 : WGS84_E2;
  const sl = Math.sin(lat * RAD), cl = Math.cos(lat * RAD);
  const n = WGS84_A / Math.sqrt(1 - e2 * sl * sl);
  return [(n + altKm) * cl * Math.cos(lon * RAD), (n + altKm) * cl * Math.sin(lon * RAD), (n * (1 - e2) + altKm) * sl];
}
function rotZ(p, ang) {
  const c = Math.cos(ang), s = Math.sin(ang);
  return [c * p[0] - s * p[1], s * p[0] + c * p[1], p[2]];
}
function gmstAt(t) {
  const o = state.orbit;
  return (o.gmst_deg + SIDEREAL_DEG_PER_DAY * (t - o.tMs) / DAY_MS) * RAD;
}
const norm = (p) => Math.hypot(p[0], p[1], p[2]);

// The satellite in TEME at time t.
function satTeme(t) {
  const o = state.orbit;
  if (Math.abs(t - o.tMs) < 500 || !state.points.length) return o.position_km;
  const p = interpolate(state.points, t);
  return rotZ(ecef(p.lat, p.lon, p.alt, state.src.earth), gmstAt(t));
}

let render3dQueued = false;
export function render3d() {
  if (render3dQueued) return;
  render3dQueued = true;
  requestAnimationFrame(() => { render3dQueued = false; paint3d(); });
}

function paint3d() {
  const dpr = window.devicePixelRatio || 1;
  const cw = canvas.clientWidth, ch = canvas.clientHeight;
  if (!cw || !ch) return;
  if (canvas.width !== Math.round(cw * dpr) || canvas.height !== Math.round(ch * dpr)) {
    canvas.width = Math.round(cw * dpr);
    canvas.height = Math.round(ch * dpr);
  }
  const ctx = canvas.getContext('2d');
  ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
  ctx.clearRect(0, 0, cw, ch);
  ctx.font = '11px system-ui, "DejaVu Sans", sans-serif';
  const o = state.orbit;
  if (!o) {
    ctx.fillStyle = '#9fb1c7';
    ctx.fillText('Draw an element set to see its orbit.', 12, 20);
    return;
  }
  const t = currentTime();
  const g = gmstAt(t);
  const ca = Math.cos(cam.az), sa = Math.sin(cam.az), ce = Math.cos(cam.el), se = Math.sin(cam.el);
  const R = [-sa, ca, 0];                    // screen right
  const U = [-se * ca, -se * sa, ce];        // screen up
  const D = [ce * ca, ce * sa, se];          // toward the viewer
  let maxR = WGS84_A * 1.1;
  for (const p of o.path_km) maxR = Math.max(maxR, norm(p));
  const s = cam.zoom * 0.46 * Math.min(cw, ch) / maxR;
  const cx = cw / 2, cy = ch / 2;
  const proj = (p) => {
    const x = p[0] * R[0] + p[1] * R[1] + p[2] * R[2];
    const y = p[0] * U[0] + p[1] * U[1] + p[2] * U[2];
    const d = p[0] * D[0] + p[1] * D[1] + p[2] * D[2];
    return { X: cx + s * x, Y: cy - s * y, d, hidden: d < 0 && x * x + y * y < WGS84_A * WGS84_A };
  };
  const behind = (p) => proj(p).hidden;

  // polyline split into the parts behind the Earth and in front of it
  const strokePath = (pts, front, style, closed) => {
    ctx.beginPath();
    let pen = false;
    const n = pts.length;
    let prev = proj(pts[0]);
    for (let i = 1; i < n + (closed ? 1 : 0); i++) {
      const cur = proj(pts[i % n]);
      const mid = [(pts[i - 1][0] + pts[i % n][0]) / 2, (pts[i - 1][1] + pts[i % n][1]) / 2, (pts[i - 1][2] + pts[i % n][2]) / 2];
      const isFront = !behind(mid);
      if (isFront === front) {
        if (!pen) { ctx.moveTo(prev.X, prev.Y); pen = true; }
        ctx.lineTo(cur.X, cur.Y);
      } else pen = false;
      prev = cur;
    }
    Object.assign(ctx, style);
    ctx.stroke();
  };
  const orbitStyle = { strokeStyle: '#f3c13a', lineWidth: 1.8 };
  const refStyle = { strokeStyle: 'rgba(180, 200, 225, 0.75)', lineWidth: 1 };
  const sat = satTeme(t);
  const satHidden = behind(sat);

  // behind the Earth
  ctx.setLineDash([4, 4]);
  strokePath(o.reference_circle_km, false, refStyle, true);
  ctx.setLineDash([]);
  strokePath(o.path_km, false, orbitStyle, o.model === 'kepler');
  if (satHidden) drawSatellite(ctx, proj, sat);

  // the Earth: disk, grid and land on the near side
  ctx.beginPath();
  ctx.arc(cx, cy, s * WGS84_A, 0, 2 * Math.PI);
  const grad = ctx.createRadialGradient(cx - s * WGS84_A * 0.3, cy - s * WGS84_A * 0.3, s * WGS84_A * 0.1, cx, cy, s * WGS84_A);
  grad.addColorStop(0, 'rgba(44, 92, 150, 0.93)');
  grad.addColorStop(1, 'rgba(18, 44, 80, 0.93)');
  ctx.fillStyle = grad;
  ctx.fill();
  ctx.strokeStyle = '#6f9bd1';
  ctx.lineWidth = 1;
  ctx.stroke();
  const cg = Math.cos(g), sg = Math.sin(g);
  const surf = (lines, style) => {
    ctx.beginPath();
    for (const line of lines) {
      let pen = false;
      for (const u of line) {
        const p = [WGS84_A * (cg * u[0] - sg * u[1]), WGS84_A * (sg * u[0] + cg * u[1]), WGS84_A * u[2]];
        const d = p[0] * D[0] + p[1] * D[1] + p[2] * D[2];
        if (d < 0) { pen = false; continue; }
        const X = cx + s * (p[0] * R[0] + p[1] * R[1]);
        const Y = cy - s * (p[0] * U[0] + p[1] * U[1] + p[2] * U[2]);
        if (pen) ctx.lineTo(X, Y); else { ctx.moveTo(X, Y); pen = true; }
      }
    }
    Object.assign(ctx, style);
    ctx.stroke();
  };
  surf(grid3d.filter((l) => !l.main).map((l) => l.pts), { strokeStyle: 'rgba(150, 185, 225, 0.35)', lineWidth: 0.7 });
  surf(grid3d.filter((l) => l.main).map((l) => l.pts), { strokeStyle: 'rgba(170, 205, 240, 0.7)', lineWidth: 1 });
  if (land3d) surf(land3d, { strokeStyle: '#9fd49a', lineWidth: 1 });

  // TEME axes from the surface outwards
  const axes = [[[1, 0, 0], 'x ♈'], [[0, 1, 0], 'y'], [[0, 0, 1], 'z']];
  for (const [a, label] of axes) {
    const from = a.map((v) => v * WGS84_A), to = a.map((v) => v * WGS84_A * 1.45);
    if (behind(to)) continue;
    const p0 = proj(from), p1 = proj(to);
    ctx.beginPath();
    ctx.moveTo(p0.X, p0.Y);
    ctx.lineTo(p1.X, p1.Y);
    ctx.strokeStyle = 'rgba(200, 210, 225, 0.6)';
    ctx.lineWidth = 1;
    ctx.stroke();
    ctx.fillStyle = 'rgba(200, 210, 225, 0.85)';
    ctx.fillText(label, p1.X + 3, p1.Y - 3);
  }

  // in front
  ctx.setLineDash([4, 4]);
  strokePath(o.reference_circle_km, true, refStyle, true);
  ctx.setLineDash([]);
  strokePath(o.path_km, true, orbitStyle, o.model === 'kepler');
  if (!satHidden) drawSatellite(ctx, proj, sat);

  ctx.fillStyle = '#9fb1c7';
  const name = state.elements ? state.elements.name || `NORAD ${state.elements.norad_id}` : '';
  ctx.fillText(`${name}  ${fmtUtc(t)}`, 8, 16);
  ctx.fillText(`TEME, GMST ${fmt(((g / RAD) % 360 + 360) % 360, 2)}°, a = ${fmt(o.semi_major_axis_km, 0)} km`, 8, 30);
}

// Look at a new orbit obliquely (60° from its normal), from the satellite's side.
export function aimCamera(o) {
  const r = o.position_km, v = o.velocity_km_s;
  if (!Array.isArray(r) || !Array.isArray(v)) return;
  const n = [r[1] * v[2] - r[2] * v[1], r[2] * v[0] - r[0] * v[2], r[0] * v[1] - r[1] * v[0]];
  const nn = norm(n), rn = norm(r);
  if (!(nn > 0) || !(rn > 0)) return;
  const a = 60 * RAD;
  const d = [0, 1, 2].map((i) => Math.cos(a) * n[i] / nn + Math.sin(a) * r[i] / rn);
  const dn = norm(d);
  cam.el = clamp(Math.asin(d[2] / dn), -80 * RAD, 80 * RAD);
  cam.az = Math.atan2(d[1], d[0]);
}

function drawSatellite(ctx, proj, sat) {
  const a = state.attitude;
  const ps = proj(sat);
  if (a && a.visible && a.body_axes_teme && state.target) {
    const tgt = rotZ(ecef(state.target.lat, state.target.lon, 0, state.src.earth), gmstAt(a.tMs));
    const pt = proj(tgt);
    ctx.beginPath();
    ctx.moveTo(ps.X, ps.Y);
    ctx.lineTo(pt.X, pt.Y);
    ctx.strokeStyle = '#d9822b';
    ctx.lineWidth = 1.5;
    ctx.stroke();
    ctx.beginPath();
    ctx.arc(pt.X, pt.Y, 3.5, 0, 2 * Math.PI);
    ctx.fillStyle = pt.hidden ? 'rgba(224, 27, 27, 0.4)' : '#e01b1b';
    ctx.fill();
    const len = 0.15 * norm(sat);
    const colours = { x: '#e5483f', y: '#25a244', z: '#3a7bef' };
    for (const k of ['x', 'y', 'z']) {
      const v = a.body_axes_teme[k];
      if (!Array.isArray(v) || v.length !== 3) continue;
      const end = proj([sat[0] + len * v[0], sat[1] + len * v[1], sat[2] + len * v[2]]);
      ctx.beginPath();
      ctx.moveTo(ps.X, ps.Y);
      ctx.lineTo(end.X, end.Y);
      ctx.strokeStyle = colours[k];
      ctx.lineWidth = 2.2;
      ctx.stroke();
      ctx.fillStyle = colours[k];
      ctx.fillText(k.toUpperCase(), end.X + 3, end.Y - 3);
    }
  }
  ctx.beginPath();
  ctx.arc(ps.X, ps.Y, 4.5, 0, 2 * Math.PI);
  ctx.fillStyle = ps.hidden ? 'rgba(46, 204, 94, 0.45)' : '#2ecc5e';
  ctx.fill();
  ctx.strokeStyle = '#0b3d18';
  ctx.lineWidth = 1;
  ctx.stroke();
}

export function setup3dInput() {
  let drag = null;
  canvas.addEventListener('pointerdown', (e) => {
    if (e.button !== 0) return;
    drag = { id: e.pointerId, x: e.clientX, y: e.clientY, az: cam.az, el: cam.el };
    try { canvas.setPointerCapture(e.pointerId); } catch (_) { /* not capturable */ }
    canvas.classList.add('dragging');
  });
  canvas.addEventListener('pointermove', (e) => {
    if (!drag || drag.id !== e.pointerId) return;
    cam.az = drag.az - (e.clientX - drag.x) * 0.008;
    cam.el = clamp(drag.el + (e.clientY - drag.y) * 0.008, -89.9 * RAD, 89.9 * RAD);
    render3d();
  });
  const end = (e) => {
    if (!drag || drag.id !== e.pointerId) return;
    drag = null;
    canvas.classList.remove('dragging');
  };
  canvas.addEventListener('pointerup', end);
  canvas.addEventListener('pointercancel', end);
  canvas.addEventListener('wheel', (e) => {
    e.preventDefault();
    cam.zoom = clamp(cam.zoom * Math.exp(-clamp(e.deltaY, -300, 300) * 0.0015), 0.3, 8);
    render3d();
  }, { passive: false });
  if (typeof ResizeObserver === 'function') new ResizeObserver(() => render3d()).observe(canvas);
  else window.addEventListener('resize', render3d);
}
