// The world map: an SVG equirectangular map (x = longitude, y = -latitude, in
// degrees) with the land, the graticule, night and twilight, the ground track
// (sunlit and eclipsed parts), the access area, the sub-satellite and target
// stars, the Sun's and the Moon's subpoints, the ground station with its
// visibility circles and the catalog dots; panned and
// zoomed through its viewBox.

import { $, svgEl } from './dom.js';
import { clamp, fmt, fmtLat, fmtLon, normLon, r3 } from './format.js';
import { state } from './state.js';

const MIN_VIEW_W = 360 / 64;

const svg = $('map');

function lineD(coords) {
  let d = '';
  for (let i = 0; i < coords.length; i++) {
    const c = coords[i];
    d += (i ? 'L' : 'M') + r3(c[0]) + ',' + r3(-c[1]);
  }
  return d;
}

// One ring of the land or of a station's circle: unwrap the longitudes so
// that a ring that crosses ±180 stays continuous, close a ring that goes round
// a pole along the pole, and repeat it shifted by ±360° where it leaves the map.
function wrappedRingD(ring) {
  if (ring.length < 3) return '';
  const pts = [];
  let prev = null;
  let shift = 0;
  for (const c of ring) {
    let x = c[0] + shift;
    if (prev != null) {
      while (x - prev > 180) { x -= 360; shift -= 360; }
      while (x - prev < -180) { x += 360; shift += 360; }
    }
    pts.push([x, c[1]]);
    prev = x;
  }
  const net = pts[pts.length - 1][0] - pts[0][0];
  if (Math.abs(net) > 180) {
    const meanLat = pts.reduce((s, p) => s + p[1], 0) / pts.length;
    const pole = meanLat < 0 ? -90 : 90;
    pts.push([pts[pts.length - 1][0], pole], [pts[0][0], pole]);
  }
  let minX = Infinity, maxX = -Infinity;
  for (const p of pts) { if (p[0] < minX) minX = p[0]; if (p[0] > maxX) maxX = p[0]; }
  let d = '';
  for (const k of [-720, -360, 0, 360, 720]) {
    if (minX + k >= 180 || maxX + k <= -180) continue;
    d += lineD(k ? pts.map((p) => [p[0] + k, p[1]]) : pts) + 'Z';
  }
  return d;
}

function polygonsOf(geom) {
  if (!geom) return [];
  if (geom.type === 'Polygon') return [geom.coordinates];
  if (geom.type === 'MultiPolygon') return geom.coordinates;
  if (geom.type === 'GeometryCollection') return geom.geometries.flatMap(polygonsOf);
  return [];
}

// Fetches the land (Natural Earth, served with the page) and draws it; answers
// its rings, arrays of [lon, lat], for the 3-D view.
export async function loadLand() {
  const res = await fetch('/static/land.geojson');
  if (!res.ok) throw new Error(`HTTP ${res.status}`);
  const data = await res.json();
  const g = $('land');
  const frag = document.createDocumentFragment();
  const feats = data.type === 'FeatureCollection' ? data.features : [data];
  const rings = [];
  for (const f of feats) {
    for (const poly of polygonsOf(f.geometry || f)) {
      const d = poly.map(wrappedRingD).join('');
      if (d) frag.append(svgEl('path', { d }));
      for (const ring of poly) rings.push(ring);
    }
  }
  g.replaceChildren(frag);
  return rings;
}

export function drawGraticule() {
  const g = $('graticule');
  for (let lon = -150; lon <= 150; lon += 30) {
    g.append(svgEl('line', { x1: lon, y1: -90, x2: lon, y2: 90, class: lon === 0 ? 'meridian0' : '' }));
  }
  for (let lat = -60; lat <= 60; lat += 30) {
    g.append(svgEl('line', { x1: -180, y1: -lat, x2: 180, y2: -lat, class: lat === 0 ? 'equator' : '' }));
  }
  const edges = $('edges');
  edges.append(
    svgEl('line', { x1: -180, y1: -90, x2: -180, y2: 90, class: 'edge' }),
    svgEl('line', { x1: 180, y1: -90, x2: 180, y2: 90, class: 'edge' }),
  );
  const labels = $('labels');
  for (let lon = -180; lon <= 180; lon += 30) {
    const t = svgEl('text', { 'data-lon': lon, 'text-anchor': 'middle' });
    t.textContent = lon === 0 ? '0°' : `${Math.abs(lon)}°${lon < 0 ? 'W' : 'E'}`;
    if (Math.abs(lon) === 180) t.textContent = '±180°';
    labels.append(t);
  }
  for (let lat = -60; lat <= 60; lat += 30) {
    const t = svgEl('text', { 'data-lat': lat });
    t.textContent = lat === 0 ? '0°' : `${Math.abs(lat)}°${lat < 0 ? 'S' : 'N'}`;
    labels.append(t);
  }
}

// Marker outlines in a unit circle, scaled to a size on screen where placed.
// Spikes alternating between radius 1 and `inner`, the first pointing up.
function spikes(n, inner) {
  let d = '';
  for (let i = 0; i < 2 * n; i++) {
    const r = i % 2 ? inner : 1;
    const a = -Math.PI / 2 + i * Math.PI / n;
    d += (i ? 'L' : 'M') + (r * Math.cos(a)).toFixed(4) + ',' + (r * Math.sin(a)).toFixed(4);
  }
  return d + 'Z';
}
const SHAPES = {
  star: spikes(5, 0.42),
  sun: spikes(12, 0.62),
  // a crescent: the left half of the unit circle less half an ellipse
  moon: 'M0,-1A1,1 0 0,0 0,1A0.45,1 0 0,1 0,-1Z',
  // a triangle on its base, the usual map sign of a ground station
  station: 'M0,-1L0.9,0.7L-0.9,0.7Z',
};

// map units (degrees) per screen pixel
function unitsPerPx() {
  const w = svg.getBoundingClientRect().width;
  return w > 0 ? state.view.w / w : 360 / 900;
}

// The placed markers by element id: {shape, pos, sizePx}, to keep their size
// on screen when the zoom changes.
const markers = new Map();

function placeMarker(id, shape, pos, sizePx) {
  const e = $(id);
  if (!pos) {
    markers.delete(id);
    e.setAttribute('visibility', 'hidden');
    return;
  }
  markers.set(id, { shape, pos, sizePx });
  const s = sizePx * unitsPerPx();
  e.setAttribute('d', SHAPES[shape]);
  e.setAttribute('transform', `translate(${r3(pos.lon)},${r3(-pos.lat)}) scale(${s.toPrecision(4)})`);
  e.setAttribute('data-lat', String(pos.lat));
  e.setAttribute('data-lon', String(pos.lon));
  e.setAttribute('visibility', 'visible');
}

export function placeStar(id, pos, sizePx) {
  placeMarker(id, 'star', pos, sizePx);
}

// The Sun's and the Moon's subpoints ({lat, lon} or null; the Moon's with
// `lit`, its illuminated fraction), with their coordinates in the markers'
// tooltips.
export function placeSunMoon(sun, moon) {
  placeMarker('subsolar', 'sun', sun, 15);
  placeMarker('sublunar', 'moon', moon, 12);
  $('subsolar-title').textContent = sun ? `Sun overhead (subsolar point): ${fmtLat(sun.lat)}, ${fmtLon(sun.lon)}` : '';
  $('sublunar-title').textContent = moon
    ? `Moon overhead (sublunar point): ${fmtLat(moon.lat)}, ${fmtLon(moon.lon)}; ${fmt(100 * moon.lit, 0)} % lit`
    : '';
}

// The ground station ({lat, lon, alt} or null) with its coordinates in the
// marker's tooltip.
export function placeStation(st) {
  placeMarker('station', 'station', st, 13);
  $('station-title').textContent = st ? `Ground station: ${fmtLat(st.lat)}, ${fmtLon(st.lon)}, ${fmt(st.alt, 0)} m` : '';
}

// The station's visibility circles: rings of [lon, lat] (see station.js), each
// with the elevation it is for; 0° is dashed, the mask solid.
export function renderStationCircles(circles) {
  const frag = document.createDocumentFragment();
  for (const c of circles) {
    const d = wrappedRingD(c.ring);
    if (!d) continue;
    const p = svgEl('path', {
      class: c.elevation > 0 ? 'station-circle station-mask' : 'station-circle station-horizon',
      'data-elevation': String(c.elevation), d,
    });
    const title = svgEl('title');
    title.textContent = `The station sees the satellite above ${fmt(c.elevation, 1)}° when its subpoint is inside`;
    p.append(title);
    frag.append(p);
  }
  $('station-circles').replaceChildren(frag);
}

// The legend's icons take the outlines of the map's markers.
export function drawLegendIcons() {
  for (const e of document.querySelectorAll('.legend path[data-shape]')) {
    e.setAttribute('d', SHAPES[e.getAttribute('data-shape')]);
  }
}

// Keep markers, dots and labels the same size on screen at any zoom.
function rescale() {
  const k = unitsPerPx();
  for (const [id, m] of markers) placeMarker(id, m.shape, m.pos, m.sizePx);
  const r = (3.2 * k).toPrecision(4);
  for (const c of $('catalog-dots').children) c.setAttribute('r', r);
  const v = state.view;
  const fs = (10 * k).toPrecision(4);
  $('labels').setAttribute('stroke-width', (2.5 * k).toPrecision(4));
  const sparse = 30 / k < 44; // less than 44 px between meridians: label every 60°
  for (const t of $('labels').children) {
    t.setAttribute('font-size', fs);
    if (t.hasAttribute('data-lon')) {
      const lon = Number(t.getAttribute('data-lon'));
      t.setAttribute('visibility', sparse && lon % 60 !== 0 && Math.abs(lon) !== 180 ? 'hidden' : 'visible');
      const x = clamp(lon, -180 + 19 * k, 180 - 19 * k);
      t.setAttribute('x', r3(x));
      t.setAttribute('y', r3(Math.min(90, v.y + v.h) - 4 * k));
    } else {
      t.setAttribute('x', r3(Math.max(-180, v.x) + 4 * k));
      t.setAttribute('y', r3(-Number(t.getAttribute('data-lat')) - 3 * k));
    }
  }
}

export function setView(v) {
  const w = clamp(v.w, MIN_VIEW_W, 360);
  const hh = w / 2;
  const x = clamp(v.x, -180, 180 - w);
  const y = clamp(v.y, -90, 90 - hh);
  state.view = { x, y, w, h: hh };
  svg.setAttribute('viewBox', `${r3(x)} ${r3(y)} ${r3(w)} ${r3(hh)}`);
  svg.classList.toggle('zoomed', w < 359.999);
  rescale();
}

function zoomAt(factor, ux, uy) {
  const v = state.view;
  const w = clamp(v.w * factor, MIN_VIEW_W, 360);
  const f = w / v.w;
  setView({ x: ux - (ux - v.x) * f, y: uy - (uy - v.y) * f, w });
}

function zoomCenter(factor) {
  const v = state.view;
  zoomAt(factor, v.x + v.w / 2, v.y + v.h / 2);
}

// screen pixel -> map units through the current viewBox
export function toMap(clientX, clientY) {
  const m = svg.getScreenCTM();
  if (!m) return null;
  const p = new DOMPoint(clientX, clientY).matrixTransform(m.inverse());
  return { x: p.x, y: p.y };
}

// onClick(clientX, clientY) runs on a click that is not the end of a drag.
export function setupMapInput(onClick) {
  let drag = null;
  svg.addEventListener('pointerdown', (e) => {
    if (e.button !== 0) return;
    drag = { id: e.pointerId, x: e.clientX, y: e.clientY, view: { ...state.view }, moved: false };
  });
  svg.addEventListener('pointermove', (e) => {
    const p = toMap(e.clientX, e.clientY);
    if (p && p.x >= -180 && p.x <= 180 && p.y >= -90 && p.y <= 90) {
      $('map-coords').textContent = `${fmtLat(-p.y)}  ${fmtLon(p.x)}`;
    }
    if (!drag || drag.id !== e.pointerId) return;
    const dx = e.clientX - drag.x;
    const dy = e.clientY - drag.y;
    if (!drag.moved && Math.hypot(dx, dy) > 4) {
      drag.moved = true;
      svg.classList.add('panning');
      try { svg.setPointerCapture(e.pointerId); } catch (_) { /* not capturable */ }
    }
    if (drag.moved) {
      const k = drag.view.w / svg.getBoundingClientRect().width;
      setView({ x: drag.view.x - dx * k, y: drag.view.y - dy * k, w: drag.view.w });
    }
  });
  const end = (e, click) => {
    if (!drag || drag.id !== e.pointerId) return;
    const wasDrag = drag.moved;
    drag = null;
    svg.classList.remove('panning');
    if (click && !wasDrag) onClick(e.clientX, e.clientY);
  };
  svg.addEventListener('pointerup', (e) => end(e, true));
  svg.addEventListener('pointercancel', (e) => end(e, false));
  svg.addEventListener('pointerleave', () => { $('map-coords').textContent = ''; });
  svg.addEventListener('wheel', (e) => {
    e.preventDefault();
    const p = toMap(e.clientX, e.clientY);
    if (!p) return;
    const factor = Math.exp(clamp(e.deltaY, -300, 300) * (e.deltaMode === 1 ? 0.05 : 0.0015));
    zoomAt(factor, p.x, p.y);
  }, { passive: false });
  $('zoom-in').addEventListener('click', () => zoomCenter(1 / 1.6));
  $('zoom-out').addEventListener('click', () => zoomCenter(1.6));
  $('zoom-reset').addEventListener('click', () => setView({ x: -180, y: -90, w: 360 }));
  if (typeof ResizeObserver === 'function') new ResizeObserver(() => rescale()).observe(svg);
  else window.addEventListener('resize', rescale);
}

// The track's line features; with `illumination` on them (sunlit, penumbra,
// umbra) each part also gets that as a class, which draws the eclipsed parts
// dashed and dimmed.
const ILLUMINATION = new Set(['sunlit', 'penumbra', 'umbra']);
export function renderTrack(fc) {
  const g = $('tracks');
  const frag = document.createDocumentFragment();
  for (const f of fc.features || []) {
    if (!f.geometry || !/LineString$/.test(f.geometry.type)) continue;
    const parts = f.geometry.type === 'LineString' ? [f.geometry.coordinates] : f.geometry.coordinates;
    const lit = f.properties && f.properties.illumination;
    const cls = ILLUMINATION.has(lit) ? `track track-${lit}` : 'track';
    for (const part of parts) {
      if (!part || part.length < 2) continue;
      frag.append(svgEl('path', { class: cls, d: lineD(part) }));
    }
  }
  g.replaceChildren(frag);
}

// The night side and the twilight bands of POST /v1/terminator: nested regions,
// drawn from the shallowest (Sun below 0°) to the deepest (below −18°), so that
// their translucent fills add up to darker bands towards the middle of the night.
export function renderNight(fc) {
  const below = (f) => f.properties && f.properties.sun_elevation_below_deg;
  const regions = ((fc && fc.features) || []).filter((f) => Number.isFinite(below(f)));
  regions.sort((a, b) => below(b) - below(a));
  const frag = document.createDocumentFragment();
  for (const f of regions) {
    const d = polygonsOf(f.geometry).map((poly) => poly.map((ring) => lineD(ring) + 'Z').join('')).join('');
    if (d) frag.append(svgEl('path', { class: 'night', 'data-below': String(below(f)), d }));
  }
  $('night').replaceChildren(frag);
}

export function renderFootprint(feature) {
  state.footprint = feature;
  const g = $('footprints');
  const frag = document.createDocumentFragment();
  for (const poly of polygonsOf(feature && feature.geometry)) {
    const d = poly.map((ring) => lineD(ring) + 'Z').join('');
    if (d) frag.append(svgEl('path', { class: 'footprint', d }));
  }
  g.replaceChildren(frag);
}

export function markStale(stale) {
  $('overlay').classList.toggle('stale', stale);
}

// The catalog's positions as dots; answers how many were drawn.
export function drawCatalogDots(features) {
  const g = $('catalog-dots');
  const frag = document.createDocumentFragment();
  let count = 0;
  for (const f of features) {
    if (!f.geometry || f.geometry.type !== 'Point') continue;
    const [lon, lat] = f.geometry.coordinates;
    if (!Number.isFinite(lon) || !Number.isFinite(lat)) continue;
    const p = f.properties || {};
    const c = svgEl('circle', { class: 'catalog-dot', cx: r3(normLon(lon)), cy: r3(-lat), r: 1 });
    const title = svgEl('title');
    title.textContent = `${p.name || 'NORAD ' + p.norad_id} (${p.norad_id}), ${fmt(p.alt_km, 0)} km`;
    c.append(title);
    frag.append(c);
    count++;
  }
  g.replaceChildren(frag);
  rescale();
  return count;
}

export function clearCatalogDots() {
  $('catalog-dots').replaceChildren();
}

// Both objects' ground tracks around a close approach's TCA, the selected
// satellite's solid and the other's dashed; none clears them.
export function renderApproachTracks(primary, secondary) {
  const frag = document.createDocumentFragment();
  for (const [fc, cls] of [[primary, 'approach-primary'], [secondary, 'approach-secondary']]) {
    for (const f of (fc && fc.features) || []) {
      if (!f.geometry || !/LineString$/.test(f.geometry.type)) continue;
      const parts = f.geometry.type === 'LineString' ? [f.geometry.coordinates] : f.geometry.coordinates;
      for (const part of parts) {
        if (part && part.length >= 2) frag.append(svgEl('path', { class: `approach-track ${cls}`, d: lineD(part) }));
      }
    }
  }
  $('approach-tracks').replaceChildren(frag);
}
