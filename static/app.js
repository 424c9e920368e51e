// satrack map page: ground track, access area, attitude and a 3-D orbit view.
// Plain JavaScript, no libraries; every request goes to the same origin.
'use strict';

(() => {
  const $ = (id) => document.getElementById(id);
  const SVGNS = 'http://www.w3.org/2000/svg';

  const DAY_MS = 86400000;
  const TRACK_DURATION_S = 86400;
  const TRACK_STEP_S = 120;
  const DEFAULT_TIME_WINDOW_DAYS = 30;
  const LIVE_INTERVAL_MS = 350; // footprint/attitude refresh while playing
  const WGS84_A = 6378.137;
  const WGS84_F = 1 / 298.257223563;
  const WGS84_E2 = WGS84_F * (2 - WGS84_F);
  const SIDEREAL_DEG_PER_DAY = 360.98564736629;
  const MIN_VIEW_W = 360 / 64;
  const RAD = Math.PI / 180;

  const state = {
    gen: 0,            // bumps on every Draw: older responses are dropped
    src: null,         // {tle, model, strict, earth, mask} of the current drawing
    elements: null,    // POST /v1/elements response
    t0: null,          // chosen time, ms
    offset: 0,         // seconds after t0 shown by the slider
    span: TRACK_DURATION_S,
    points: [],        // track samples [{t, lon, lat, alt}]
    footprint: null,   // last footprint feature
    orbit: null,       // POST /v1/orbit response + tMs
    target: null,      // {lat, lon}
    attitude: null,    // last attitude response + tMs
    attitudeSeq: 0,
    attitudeShown: 0,
    playing: false,
    timeAuto: true,    // the time field still holds the automatic default
    timeExact: null,   // ms behind the time field when set by the page
    view: { x: -180, y: -90, w: 360, h: 180 },
    catalog: null,     // last positions response
    camFor: null,      // element set the 3-D camera was aimed for
  };

  // ---------- small helpers ----------

  function svgEl(name, attrs) {
    const e = document.createElementNS(SVGNS, name);
    if (attrs) for (const k in attrs) e.setAttribute(k, attrs[k]);
    return e;
  }
  function h(tag, attrs, ...children) {
    const e = document.createElement(tag);
    if (attrs) for (const k in attrs) {
      if (k === 'class') e.className = attrs[k];
      else if (k === 'text') e.textContent = attrs[k];
      else e.setAttribute(k, attrs[k]);
    }
    for (const c of children) if (c != null) e.append(c);
    return e;
  }
  const clamp = (v, lo, hi) => Math.min(hi, Math.max(lo, v));
  const r3 = (v) => Math.round(v * 1000) / 1000;
  function fmt(v, digits) {
    if (v == null || !Number.isFinite(v)) return '–';
    return v.toFixed(digits);
  }
  function fmtSmall(v) {
    if (v == null || !Number.isFinite(v)) return '–';
    if (v !== 0 && Math.abs(v) < 1e-3) return v.toExponential(2);
    return v.toFixed(4);
  }
  function parseTime(s) {
    if (typeof s !== 'string') return NaN;
    // keep at most milliseconds: the epoch comes with microseconds
    return Date.parse(s.replace(/(\.\d{3})\d+/, '$1'));
  }
  const toIso = (ms) => new Date(ms).toISOString();
  function fmtUtc(ms) {
    if (!Number.isFinite(ms)) return '–';
    return new Date(ms).toISOString().slice(0, 19).replace('T', ' ') + ' UTC';
  }
  function fmtLat(v) { return Number.isFinite(v) ? `${Math.abs(v).toFixed(3)}° ${v >= 0 ? 'N' : 'S'}` : '–'; }
  function fmtLon(v) { return Number.isFinite(v) ? `${Math.abs(v).toFixed(3)}° ${v >= 0 ? 'E' : 'W'}` : '–'; }
  function fmtOffset(s) {
    const m = Math.round(s / 60);
    return `+${String(Math.floor(m / 60)).padStart(2, '0')}:${String(m % 60).padStart(2, '0')} h`;
  }
  function normLon(lon) {
    let l = ((lon + 180) % 360 + 360) % 360 - 180;
    if (l === -180 && lon > 0) l = 180;
    return l;
  }

  // ---------- the API ----------

  async function api(path, body) {
    let res;
    try {
      res = await fetch(path, {
        method: 'POST',
        headers: {
          'content-type': 'application/json',
          accept: 'application/json, application/geo+json, application/problem+json',
        },
        body: JSON.stringify(body),
      });
    } catch (err) {
      return {
        ok: false, status: 0,
        problem: { title: 'No connection', detail: `could not reach the satrack service (${err && err.message ? err.message : err})` },
      };
    }
    const text = await res.text().catch(() => '');
    let data = null;
    try { data = text ? JSON.parse(text) : null; } catch (_) { data = null; }
    if (res.ok) {
      if (data == null) {
        return { ok: false, status: res.status, problem: { title: 'Bad response', detail: `${path} answered with no JSON` } };
      }
      return { ok: true, status: res.status, data };
    }
    let problem = data && typeof data === 'object' && !Array.isArray(data) ? data : null;
    if (!problem) {
      problem = { title: res.statusText || 'Error', detail: `HTTP ${res.status}${text ? ': ' + text.slice(0, 200) : ''}` };
    }
    if (!problem.detail) problem.detail = problem.title || `HTTP ${res.status}`;
    return { ok: false, status: res.status, problem };
  }

  // ---------- form, time field ----------

  function readForm() {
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

  function readTime() {
    const v = $('time').value;
    if (!v) return NaN;
    if (state.timeExact != null && v === timeFieldValue(state.timeExact)) return state.timeExact;
    return Date.parse(v + 'Z');
  }

  function setTimeNote(text) { $('time-note').textContent = text || ''; }

  // The default time: now, or the element set's epoch when now is far from it.
  function applyDefaultTime(epochIso) {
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

  function setStatus(text) { $('status').textContent = text || ''; }

  // ---------- problems (application/problem+json) ----------

  const FIELD_NAMES = {
    '/start': 'Time (UTC)', '/time': 'Time (UTC)', '/min_elevation_deg': 'Elevation mask',
    '/model': 'Model', '/earth': 'Earth', '/strict': 'strict', '/target': 'Target',
  };

  function clearProblems() {
    for (const id of ['tle-error', 'form-error']) {
      const box = $(id);
      box.hidden = true;
      box.replaceChildren();
    }
    $('tle').removeAttribute('aria-invalid');
    $('time').removeAttribute('aria-invalid');
    $('mask').removeAttribute('aria-invalid');
  }

  function locationText(e) {
    const parts = [];
    if (e.line != null) parts.push(`line ${e.line}`);
    if (Array.isArray(e.columns) && e.columns.length === 2) {
      const [a, b] = e.columns;
      parts.push(a === b ? `column ${a}` : `columns ${a}-${b}`);
    }
    let s = parts.join(', ');
    if (e.field) s += `${s ? ' ' : ''}(${e.field})`;
    return s;
  }

  // The offending line with a caret under the offending columns.
  function caretSnippet(e) {
    if (e.line == null) return null;
    const lines = $('tle').value.split(/\r?\n/);
    const text = lines[e.line - 1];
    if (text == null) return null;
    const pre = h('pre');
    const cols = Array.isArray(e.columns) && e.columns.length === 2 ? e.columns : null;
    // a window of the line that ends just after the offending columns
    let from = 0;
    if (cols) from = Math.max(0, cols[0] - 1 - 26);
    const lead = from > 0 ? '…' : '';
    pre.append(lead + text.slice(from) + '\n');
    if (cols) {
      const [a, b] = cols;
      pre.append(' '.repeat(lead.length + Math.max(0, a - 1 - from)),
        h('span', { class: 'caret', text: '^'.repeat(Math.max(1, b - a + 1)) }));
    }
    return pre;
  }

  function selectInTextarea(e) {
    const ta = $('tle');
    const lines = ta.value.split('\n');
    if (e.line == null || e.line < 1 || e.line > lines.length) return;
    let start = 0;
    for (let i = 0; i < e.line - 1; i++) start += lines[i].length + 1;
    let end = start + lines[e.line - 1].length;
    if (Array.isArray(e.columns) && e.columns.length === 2) {
      end = start + Math.min(lines[e.line - 1].length, e.columns[1]);
      start = start + Math.max(0, e.columns[0] - 1);
    }
    ta.focus();
    ta.setSelectionRange(start, Math.max(start, end));
  }

  function showProblem(problem) {
    const errors = Array.isArray(problem.errors) ? problem.errors : [];
    const tleErrors = errors.filter((e) => (e.pointer || '').startsWith('/tle') || e.line != null);
    const isTle = tleErrors.length > 0 || /element-set/.test(problem.type || '');
    const box = isTle ? $('tle-error') : $('form-error');
    box.replaceChildren();
    box.append(h('div', { class: 'title', text: problem.title || 'Error' }));
    const shown = isTle ? tleErrors : errors;
    if (shown.length === 0 || !shown.some((e) => e.message === problem.detail)) {
      box.append(h('div', { class: 'detail', text: problem.detail }));
    }
    if (shown.length) {
      const ul = h('ul');
      for (const e of shown) {
        const li = h('li');
        const where = isTle ? locationText(e) : (FIELD_NAMES[e.pointer] || e.pointer || '');
        if (where) {
          if (isTle && e.line != null) {
            const a = h('a', { class: 'where', href: '#tle', text: where, title: 'select in the text' });
            a.addEventListener('click', (ev) => { ev.preventDefault(); selectInTextarea(e); });
            li.append(a, ': ');
          } else {
            li.append(h('span', { class: 'where', text: where }), ': ');
          }
        }
        li.append(e.message || '');
        if (isTle) {
          const snip = caretSnippet(e);
          if (snip) li.append(snip);
        }
        ul.append(li);
      }
      box.append(ul);
    }
    box.hidden = false;
    if (isTle) $('tle').setAttribute('aria-invalid', 'true');
    for (const e of errors) {
      if (e.pointer === '/time' || e.pointer === '/start') $('time').setAttribute('aria-invalid', 'true');
      if (e.pointer === '/min_elevation_deg') $('mask').setAttribute('aria-invalid', 'true');
    }
  }

  function showLocalError(message, fieldId) {
    const box = $('form-error');
    box.replaceChildren(h('div', { class: 'title', text: 'Check the form' }), h('div', { text: message }));
    box.hidden = false;
    if (fieldId) $(fieldId).setAttribute('aria-invalid', 'true');
  }

  // ---------- the map ----------

  const svg = $('map');

  function lineD(coords) {
    let d = '';
    for (let i = 0; i < coords.length; i++) {
      const c = coords[i];
      d += (i ? 'L' : 'M') + r3(c[0]) + ',' + r3(-c[1]);
    }
    return d;
  }

  // One ring of the land: unwrap the longitudes so that a ring that crosses
  // ±180 stays continuous, close a ring that goes round a pole along the pole,
  // and repeat it shifted by ±360° where it leaves the map.
  function landRingD(ring) {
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

  let landRings = []; // for the 3-D view: arrays of [lon, lat]

  async function loadLand() {
    let data;
    try {
      const res = await fetch('/static/land.geojson');
      if (!res.ok) throw new Error(`HTTP ${res.status}`);
      data = await res.json();
    } catch (err) {
      setStatus(`Could not load the land outlines (${err.message}).`);
      return;
    }
    const g = $('land');
    const frag = document.createDocumentFragment();
    const feats = data.type === 'FeatureCollection' ? data.features : [data];
    landRings = [];
    for (const f of feats) {
      for (const poly of polygonsOf(f.geometry || f)) {
        const d = poly.map(landRingD).join('');
        if (d) frag.append(svgEl('path', { d }));
        for (const ring of poly) landRings.push(ring);
      }
    }
    g.replaceChildren(frag);
    land3d = null;
    render3d();
  }

  function drawGraticule() {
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

  const STAR_D = (() => {
    let d = '';
    for (let i = 0; i < 10; i++) {
      const r = i % 2 ? 0.42 : 1;
      const a = -Math.PI / 2 + i * Math.PI / 5;
      d += (i ? 'L' : 'M') + (r * Math.cos(a)).toFixed(4) + ',' + (r * Math.sin(a)).toFixed(4);
    }
    return d + 'Z';
  })();

  // map units (degrees) per screen pixel
  function unitsPerPx() {
    const w = svg.getBoundingClientRect().width;
    return w > 0 ? state.view.w / w : 360 / 900;
  }

  const markers = { subpoint: null, target: null };

  function placeStar(id, pos, sizePx) {
    const e = $(id);
    markers[id] = pos;
    if (!pos) { e.setAttribute('visibility', 'hidden'); return; }
    const s = sizePx * unitsPerPx();
    e.setAttribute('d', STAR_D);
    e.setAttribute('transform', `translate(${r3(pos.lon)},${r3(-pos.lat)}) scale(${s.toPrecision(4)})`);
    e.setAttribute('visibility', 'visible');
  }

  // Keep markers, dots and labels the same size on screen at any zoom.
  function rescale() {
    const k = unitsPerPx();
    if (markers.subpoint) placeStar('subpoint', markers.subpoint, 10);
    if (markers.target) placeStar('target', markers.target, 9);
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

  function setView(v) {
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
  function toMap(clientX, clientY) {
    const m = svg.getScreenCTM();
    if (!m) return null;
    const p = new DOMPoint(clientX, clientY).matrixTransform(m.inverse());
    return { x: p.x, y: p.y };
  }

  function setupMapInput() {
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
      if (click && !wasDrag) onMapClick(e.clientX, e.clientY);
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

  function renderTrack(fc) {
    const g = $('tracks');
    const frag = document.createDocumentFragment();
    const line = (fc.features || []).find((f) => f.geometry && /LineString$/.test(f.geometry.type));
    let parts = [];
    if (line) parts = line.geometry.type === 'LineString' ? [line.geometry.coordinates] : line.geometry.coordinates;
    for (const part of parts) {
      if (!part || part.length < 2) continue;
      frag.append(svgEl('path', { class: 'track', d: lineD(part) }));
    }
    g.replaceChildren(frag);
  }

  function renderFootprint(feature) {
    state.footprint = feature;
    const g = $('footprints');
    const frag = document.createDocumentFragment();
    for (const poly of polygonsOf(feature && feature.geometry)) {
      const d = poly.map((ring) => lineD(ring) + 'Z').join('');
      if (d) frag.append(svgEl('path', { class: 'footprint', d }));
    }
    g.replaceChildren(frag);
  }

  function parseTrackPoints(fc) {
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

  // Sub-satellite point at time t, linear between the track samples.
  function interpolate(t) {
    const p = state.points;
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

  const currentTime = () => (state.t0 == null ? NaN : state.t0 + state.offset * 1000);

  function updateMarker() {
    const t = currentTime();
    const pos = interpolate(t);
    placeStar('subpoint', pos, 10);
    $('slider-out').textContent = fmtOffset(state.offset);
    $('shown-time').textContent = fmtUtc(t);
    renderSatInfo(pos);
  }

  function markStale(stale) {
    $('overlay').classList.toggle('stale', stale);
  }

  // ---------- results panels ----------

  function kv(dl, rows) {
    dl.replaceChildren();
    for (const [k, v] of rows) dl.append(h('dt', { text: k }), h('dd', { text: v }));
  }

  function renderSatInfo(pos) {
    const el = state.elements;
    const dl = $('sat-info');
    if (!el) { dl.replaceChildren(); return; }
    const fp = state.footprint && state.footprint.properties;
    const rows = [
      ['Name', el.name || '(no name line)'],
      ['NORAD id', String(el.norad_id)],
      ['Epoch (UTC)', fmtUtc(parseTime(el.epoch))],
      ['Period (min)', fmt(el.period_min, 2)],
      ['Perigee / apogee (km)', `${fmt(el.perigee_altitude_km, 1)} / ${fmt(el.apogee_altitude_km, 1)}`],
      ['Inclination (deg)', fmt(el.inclination_deg, 4)],
      ['Shown time', fmtUtc(currentTime())],
    ];
    if (pos) {
      rows.push(['Sub-satellite point', `${fmtLat(pos.lat)}, ${fmtLon(pos.lon)}`]);
      rows.push(['Altitude (km)', fmt(pos.alt, 1)]);
    }
    if (fp) {
      const ago = Math.round((currentTime() - parseTime(fp.time)) / 60000);
      const tag = Math.abs(ago) >= 1 ? ` (at ${fmtUtc(parseTime(fp.time))})` : '';
      rows.push([`Access area λ (deg)${tag}`, fp.empty ? 'empty' : fmt(fp.earth_central_angle_deg, 3)]);
      if (fp.pole) rows.push(['Access area contains', `the ${fp.pole} pole`]);
    }
    kv(dl, rows);
  }

  function renderAttitude() {
    const box = $('attitude');
    const a = state.attitude;
    box.replaceChildren();
    if (!a) { box.append(h('p', { class: 'note', text: 'Click the map to set a target.' })); return; }
    box.dataset.visible = a.visible ? 'yes' : 'no';
    const verdict = h('p', { class: `verdict ${a.visible ? 'yes' : 'no'}`, text: `Visible: ${a.visible ? 'yes' : 'no'}` });
    box.append(verdict);
    if (!a.visible && a.reason) box.append(h('p', { class: 'note reason', text: `Reason: ${a.reason}` }));
    const dl = h('dl', { class: 'kv' });
    const rows = [
      ['Target', `${fmtLat(state.target.lat)}, ${fmtLon(state.target.lon)}`],
      ['Time (UTC)', fmtUtc(a.tMs)],
      ['Elevation from target (deg)', fmt(a.target_elevation_deg, 3)],
      ['Azimuth from target (deg)', fmt(a.target_azimuth_deg, 3)],
      ['Central angle / max (deg)', `${fmt(a.central_angle_deg, 3)} / ${fmt(a.max_central_angle_deg, 3)}`],
      ['Off-nadir (deg)', fmt(a.off_nadir_deg, 3)],
      ['Slant range (km)', fmt(a.slant_range_km, 1)],
    ];
    if (a.visible) {
      const r = a.rotations || {};
      rows.push([`Rotations ${r.sequence || 'XZY'} (deg)`, `x ${fmt(r.x_deg, 3)}, z ${fmt(r.z_deg, 3)}, y ${fmt(r.y_deg, 3)}`]);
      const q = a.quaternion_body_to_lvlh || {};
      rows.push(['Quaternion body→LVLH (w, x, y, z)', `${fmt(q.w, 5)}, ${fmt(q.x, 5)}, ${fmt(q.y, 5)}, ${fmt(q.z, 5)}`]);
      rows.push(['Pointing error (deg)', fmtSmall(a.pointing_error_deg)]);
    }
    kv(dl, rows);
    box.append(dl);
  }

  function renderAttitudeProblem(problem) {
    const box = $('attitude');
    delete box.dataset.visible;
    box.replaceChildren(h('div', { class: 'problem' },
      h('div', { class: 'title', text: problem.title || 'Error' }), h('div', { text: problem.detail })));
  }

  // ---------- requests for the shown time ----------

  async function fetchFootprint(t, gen) {
    const s = state.src;
    const res = await api('/v1/footprint', {
      tle: s.tle, model: s.model, strict: s.strict, time: toIso(t), min_elevation_deg: s.mask, earth: s.earth,
    });
    if (gen !== state.gen) return;
    if (res.ok) { renderFootprint(res.data); renderSatInfo(interpolate(currentTime())); }
  }

  async function fetchAttitude(t, gen) {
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
  function requestLive(now) {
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

  // ---------- Draw ----------

  async function draw() {
    const gen = ++state.gen;
    stopPlaying(false);
    clearProblems();
    const f = readForm();
    if (!Number.isFinite(f.mask)) {
      showLocalError('Elevation mask: enter a number of degrees from 0 to 90.', 'mask');
      return;
    }
    if (!f.tle.trim()) {
      showProblem({ title: 'No element set', detail: 'Paste a TLE (two lines) or a 3LE (a name line and two lines).', type: 'element-set' });
      return;
    }
    setStatus('Drawing…');
    $('draw').disabled = true;
    try {
      const base = { tle: f.tle, model: f.model, strict: f.strict };
      const el = await api('/v1/elements', base);
      if (gen !== state.gen) return;
      if (!el.ok) {
        showProblem(el.problem);
        markStale(true);
        setStatus(state.src ? 'The map still shows the previous drawing.' : '');
        return;
      }
      if (state.timeAuto) applyDefaultTime(el.data.epoch);
      const t0 = readTime();
      if (!Number.isFinite(t0)) {
        showLocalError('Time (UTC): enter a date and time.', 'time');
        setStatus('');
        return;
      }
      const iso = toIso(t0);
      const [gt, fp, orb] = await Promise.all([
        api('/v1/ground-track', {
          ...base, start: iso, duration_s: TRACK_DURATION_S, step_s: TRACK_STEP_S, earth: f.earth, points: true,
        }),
        api('/v1/footprint', { ...base, time: iso, min_elevation_deg: f.mask, earth: f.earth }),
        api('/v1/orbit', { ...base, time: iso, points: 360 }),
      ]);
      if (gen !== state.gen) return;
      const bad = [gt, fp, orb].find((r) => !r.ok);
      if (bad) {
        showProblem(bad.problem);
        markStale(true);
        setStatus(state.src ? 'The map still shows the previous drawing.' : '');
        return;
      }
      state.src = { ...base, earth: f.earth, mask: f.mask };
      state.elements = el.data;
      state.t0 = t0;
      state.offset = 0;
      state.points = parseTrackPoints(gt.data);
      const last = state.points.length ? state.points[state.points.length - 1].t : t0 + TRACK_DURATION_S * 1000;
      state.span = Math.max(TRACK_STEP_S, Math.round((last - t0) / 1000));
      const slider = $('slider');
      slider.max = String(state.span);
      slider.value = '0';
      state.orbit = { ...orb.data, tMs: parseTime(orb.data.time) };
      if (state.camFor !== f.tle) { state.camFor = f.tle; aimCamera(state.orbit); }
      renderTrack(gt.data);
      renderFootprint(fp.data);
      markStale(false);
      updateMarker();
      render3d();
      const name = el.data.name || `NORAD ${el.data.norad_id}`;
      setStatus(`${name}: 24 h track from ${fmtUtc(t0)}, ${f.model === 'kepler' ? 'Kepler' : 'SGP4'}.`);
      if (state.target) fetchAttitude(t0, gen);
      if (state.catalog) plotCatalog();
    } finally {
      if (gen === state.gen) $('draw').disabled = false;
    }
  }

  function onMapClick(clientX, clientY) {
    const p = toMap(clientX, clientY);
    if (!p || p.x < -180 || p.x > 180 || p.y < -90 || p.y > 90) return;
    const lat = clamp(-p.y, -90, 90);
    const lon = normLon(p.x);
    state.target = { lat, lon };
    placeStar('target', { lat, lon }, 9);
    if (!state.src) {
      renderAttitudeProblem({ title: 'Nothing drawn yet', detail: 'Draw an element set first.' });
      return;
    }
    $('attitude').replaceChildren(h('p', { class: 'note', text: 'Solving the attitude…' }));
    fetchAttitude(currentTime(), state.gen);
  }

  // ---------- playback ----------

  let lastFrame = 0;
  function frame(ts) {
    if (!state.playing) return;
    const dt = lastFrame ? Math.min(0.25, (ts - lastFrame) / 1000) : 0;
    lastFrame = ts;
    state.offset = Math.min(state.span, state.offset + dt * Number($('speed').value));
    $('slider').value = String(state.offset);
    updateMarker();
    render3d();
    requestLive(false);
    if (state.offset >= state.span) { stopPlaying(true); return; }
    requestAnimationFrame(frame);
  }

  function startPlaying() {
    if (!state.src || state.playing) return;
    if (state.offset >= state.span) state.offset = 0;
    state.playing = true;
    lastFrame = 0;
    $('play').innerHTML = '&#10074;&#10074; Pause';
    $('play').setAttribute('aria-label', 'Pause');
    requestAnimationFrame(frame);
  }

  function stopPlaying(refresh) {
    const was = state.playing;
    state.playing = false;
    $('play').innerHTML = '&#9654; Play';
    $('play').setAttribute('aria-label', 'Play');
    if (was && refresh) requestLive(true);
  }

  function setupPlayer() {
    $('play').addEventListener('click', () => (state.playing ? stopPlaying(true) : startPlaying()));
    const slider = $('slider');
    slider.addEventListener('input', () => {
      if (!state.src) return;
      if (state.playing) stopPlaying(false);
      state.offset = Number(slider.value);
      updateMarker();
      render3d();
      requestLive(false);
    });
    slider.addEventListener('change', () => { if (state.src) requestLive(true); });
  }

  // ---------- catalog ----------

  async function plotCatalog() {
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
    const g = $('catalog-dots');
    const frag = document.createDocumentFragment();
    let count = 0;
    for (const f of res.data.features || []) {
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

  function setupCatalog() {
    $('catalog-draw').addEventListener('click', plotCatalog);
    $('catalog-clear').addEventListener('click', () => {
      state.catalog = null;
      $('catalog-dots').replaceChildren();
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

  // ---------- 3-D view ----------

  const canvas = $('view3d');
  const cam = { az: 35 * RAD, el: 28 * RAD, zoom: 1 };
  let land3d = null; // Earth-fixed unit vectors of the land rings
  let grid3d = null;

  function unitFromLatLon(lat, lon) {
    const cl = Math.cos(lat * RAD);
    return [cl * Math.cos(lon * RAD), cl * Math.sin(lon * RAD), Math.sin(lat * RAD)];
  }

  function buildEarthLines() {
    if (!land3d && landRings.length) {
      land3d = landRings.map((ring) => ring.map((c) => unitFromLatLon(c[1], c[0])));
    }
    if (!grid3d) {
      grid3d = [];
      for (let lon = -180; lon < 180; lon += 30) {
        const line = [];
        for (let lat = -90; lat <= 90; lat += 5) line.push(unitFromLatLon(lat, lon));
        grid3d.push({ pts: line, main: lon === 0 });
      }
      for (let lat = -60; lat <= 60; lat += 30) {
        const line = [];
        for (let lon = -180; lon <= 180; lon += 5) line.push(unitFromLatLon(lat, lon));
        grid3d.push({ pts: line, main: lat === 0 });
      }
    }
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
    const p = interpolate(t);
    return rotZ(ecef(p.lat, p.lon, p.alt, state.src.earth), gmstAt(t));
  }

  let render3dQueued = false;
  function render3d() {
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
    buildEarthLines();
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
    if (satHidden) drawSatellite(ctx, proj, sat, t);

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
    if (!satHidden) drawSatellite(ctx, proj, sat, t);

    ctx.fillStyle = '#9fb1c7';
    const name = state.elements ? state.elements.name || `NORAD ${state.elements.norad_id}` : '';
    ctx.fillText(`${name}  ${fmtUtc(t)}`, 8, 16);
    ctx.fillText(`TEME, GMST ${fmt(((g / RAD) % 360 + 360) % 360, 2)}°, a = ${fmt(o.semi_major_axis_km, 0)} km`, 8, 30);
  }

  // Look at a new orbit obliquely (60° from its normal), from the satellite's side.
  function aimCamera(o) {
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

  function drawSatellite(ctx, proj, sat, t) {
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

  function setup3dInput() {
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

  // ---------- start ----------

  function setupForm() {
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

  function start() {
    drawGraticule();
    setupMapInput();
    setupPlayer();
    setupCatalog();
    setup3dInput();
    setupForm();
    setView(state.view);
    render3d();
    loadLand();
    draw();
  }

  start();
})();
