// The selected pass as an operator looks at it: a polar sky plot of its track
// (azimuth around, north up and east right, elevation inward with 90° at the
// centre), and the Doppler shift of the downlink against time. Both are SVG,
// redrawn whole when the pass or its track changes; the marker of the shown
// time moves on its own.

import { $, svgEl } from './dom.js';
import { fmt, fmtUtc } from './format.js';

const R = 100; // the horizon's radius in the sky plot's units

// Sky plot coordinates of a direction: the centre is the zenith.
function skyXY(az, el) {
  const r = R * (90 - Math.max(-5, Math.min(90, el))) / 90;
  const a = (az * Math.PI) / 180;
  return [r * Math.sin(a), -r * Math.cos(a)];
}

function text(x, y, s, cls, anchor) {
  const t = svgEl('text', { x: x.toFixed(1), y: y.toFixed(1), class: cls, 'text-anchor': anchor || 'middle' });
  t.textContent = s;
  return t;
}

function titled(el, s) {
  const t = svgEl('title');
  t.textContent = s;
  el.append(t);
  return el;
}

// The sky's grid: the horizon, 30° and 60° rings, the mask ring when above 0°,
// a spoke every 30° and the cardinal points.
function skyGrid(svg, mask) {
  for (const el of [0, 30, 60]) {
    svg.append(svgEl('circle', { class: el ? 'sky-ring' : 'sky-horizon', r: (R * (90 - el)) / 90 }));
    if (el) svg.append(text(2, -(R * (90 - el)) / 90 - 2, `${el}°`, 'sky-label', 'start'));
  }
  if (mask > 0) {
    const ring = titled(svgEl('circle', { class: 'sky-mask', r: (R * (90 - mask)) / 90 }), `elevation mask ${fmt(mask, 1)}°`);
    svg.append(ring);
  }
  for (let az = 0; az < 360; az += 30) {
    const [x, y] = skyXY(az, 0);
    svg.append(svgEl('line', { class: 'sky-spoke', x1: 0, y1: 0, x2: x.toFixed(2), y2: y.toFixed(2) }));
  }
  for (const [s, az] of [['N', 0], ['E', 90], ['S', 180], ['W', 270]]) {
    const a = (az * Math.PI) / 180;
    svg.append(text((R + 10) * Math.sin(a), -(R + 10) * Math.cos(a) + 4, s, 'sky-cardinal'));
  }
}

// A pass's event on the sky plot: a labelled mark with its time and direction.
function skyEvent(name, time, az, el, cls) {
  const [x, y] = skyXY(az, el);
  const g = svgEl('g', { class: `sky-event ${cls}`, 'data-event': name });
  g.append(svgEl('circle', { cx: x.toFixed(2), cy: y.toFixed(2), r: 3.2 }));
  // the label on the side towards the centre, so that it stays inside the plot
  const right = x > 30;
  g.append(text(x + (right ? -5 : 5), y - 4, name, 'sky-event-label', right ? 'end' : 'start'));
  titled(g, `${name} ${fmtUtc(time)}: azimuth ${fmt(az, 1)}°, elevation ${fmt(el, 1)}°`);
  return g;
}

/**
 * The horizon mask `points` ([[az, el], …], at least two) at azimuth `az`:
 * linear between its neighbours in azimuth, through north, as the API takes it.
 */
export function maskAt(points, az) {
  const sorted = [...points].sort((a, b) => a[0] - b[0]);
  for (let k = 0; k < sorted.length; k++) {
    const a = sorted[k], b = sorted[(k + 1) % sorted.length];
    const span = (((b[0] - a[0]) % 360) + 360) % 360 || 360;
    const into = (((az - a[0]) % 360) + 360) % 360;
    if (into <= span) return a[1] + ((b[1] - a[1]) * into) / span;
  }
  return sorted[0][1];
}

// The horizon mask's shape: the sky below the mask line, a ring between the
// horizon circle and the line drawn every degree (and at every point).
function skyHorizonMask(svg, points) {
  const azimuths = [...new Set([...Array(360).keys(), ...points.map((p) => p[0])])].sort((a, b) => a - b);
  let d = '';
  azimuths.forEach((az, i) => {
    const [x, y] = skyXY(az, maskAt(points, az));
    d += `${i ? 'L' : 'M'}${x.toFixed(2)},${y.toFixed(2)}`;
  });
  // the horizon circle the other way round, so that the ring between is filled
  d += `ZM0,${-R}A${R},${R} 0 1 0 0,${R}A${R},${R} 0 1 0 0,${-R}Z`;
  const path = svgEl('path', { class: 'sky-horizon-mask', d, 'data-points': String(points.length) });
  svg.append(titled(path, `horizon mask: ${points.length} points`));
}

/** A rotator command as the direction it points: past 90° a flip mount looks back over the zenith. */
function pointing(az, el) {
  return el > 90 ? [(az + 180) % 360, 180 - el] : [((az % 360) + 360) % 360, el];
}

/**
 * Draws the sky plot of `pass` (a /v1/passes pass with aosMs, tcaMs, losMs)
 * from its `track` (look angles from AOS to LOS, or null while it loads),
 * with the elevation `mask`, the station's horizon mask `horizon` (points,
 * or null) and, when the station has a rotator, where its commands point
 * (`rotatorPath`: {mode, points: [{az, el}]} from the pass's track).
 */
export function drawSkyPlot(pass, track, mask, horizon, rotatorPath) {
  const svg = $('skyplot');
  const title = $('skyplot-title');
  svg.replaceChildren(title);
  skyGrid(svg, mask);
  if (horizon && horizon.length >= 2) skyHorizonMask(svg, horizon);
  if (!pass) { title.textContent = 'Sky plot: no pass selected'; return; }
  title.textContent = `Sky plot of the pass from ${fmtUtc(pass.aosMs)}: rises at azimuth ${fmt(pass.aos_azimuth_deg, 0)}°, `
    + `highest ${fmt(pass.max_elevation_deg, 1)}° at azimuth ${fmt(pass.tca_azimuth_deg, 0)}°, `
    + `sets at azimuth ${fmt(pass.los_azimuth_deg, 0)}°`;
  if (track && track.length > 1) {
    let d = '';
    track.forEach((p, i) => {
      const [x, y] = skyXY(p.az, p.el);
      d += `${i ? 'L' : 'M'}${x.toFixed(2)},${y.toFixed(2)}`;
    });
    svg.append(svgEl('path', { class: 'sky-track', d, 'data-samples': String(track.length) }));
  }
  if (rotatorPath && rotatorPath.points.length > 1) {
    let d = '';
    rotatorPath.points.forEach((p, i) => {
      const [x, y] = skyXY(...pointing(p.az, p.el));
      d += `${i ? 'L' : 'M'}${x.toFixed(2)},${y.toFixed(2)}`;
    });
    const path = svgEl('path', { class: 'sky-rotator', d, 'data-mode': rotatorPath.mode, 'data-samples': String(rotatorPath.points.length) });
    svg.append(titled(path, `where the rotator points (${rotatorPath.mode} mode)`));
  }
  const tcaEl = pass.max_elevation_deg;
  const aosEl = track && track.length ? track[0].el : mask;
  const losEl = track && track.length ? track[track.length - 1].el : mask;
  svg.append(
    skyEvent('AOS', pass.aosMs, pass.aos_azimuth_deg, aosEl, 'sky-aos'),
    skyEvent('TCA', pass.tcaMs, pass.tca_azimuth_deg, tcaEl, 'sky-tca'),
    skyEvent('LOS', pass.losMs, pass.los_azimuth_deg, losEl, 'sky-los'),
  );
  const now = svgEl('circle', { id: 'sky-now', class: 'sky-now', r: 4.5, visibility: 'hidden' });
  svg.append(titled(now, 'the satellite at the shown time'));
}

/** The direction under a click on the sky plot at client (x, y): {az, el}, degrees. */
export function skyDirectionAt(clientX, clientY) {
  const svg = $('skyplot');
  const m = svg.getScreenCTM();
  if (!m) return null;
  const p = new DOMPoint(clientX, clientY).matrixTransform(m.inverse());
  const r = Math.hypot(p.x, p.y);
  if (r > R * (95 / 90)) return null;
  const az = ((Math.atan2(p.x, -p.y) * 180) / Math.PI + 360) % 360;
  return { az, el: Math.max(-5, Math.min(90, 90 - (r * 90) / R)) };
}

/**
 * Draws the rotator's commands through `pass` from `track` (samples with
 * t, ms, and the commands raz, rel) against its `rotator` summary and
 * `ranges` ({az: [min, max], el: [0, max]}); without a track, says so.
 */
export function drawRotator(pass, track, rotator, ranges) {
  const fig = $('rotator-fig');
  const svg = $('rotator');
  const title = $('rotator-title');
  const caption = $('rotator-caption');
  svg.replaceChildren(title);
  svg.dataset.state = 'empty';
  fig.hidden = !ranges;
  if (!ranges) return;
  if (!pass || !track || track.length < 2 || !rotator) {
    title.textContent = 'Rotator commands: no pass';
    caption.textContent = pass ? 'Computing the rotator commands…' : 'Select a pass to see the rotator commands.';
    return;
  }
  const t0 = track[0].t;
  const t1 = track[track.length - 1].t > t0 ? track[track.length - 1].t : t0 + 1000;
  const [a0, a1] = ranges.az;
  const X = (t) => BOX.x0 + ((t - t0) / (t1 - t0)) * (BOX.x1 - BOX.x0);
  const Y = (az) => BOX.y1 - ((az - a0) / (a1 - a0)) * (BOX.y1 - BOX.y0);
  const E = (el) => BOX.y1 - (el / ranges.el[1]) * (BOX.y1 - BOX.y0);
  svg.append(svgEl('rect', { class: 'rot-frame', x: BOX.x0, y: BOX.y0, width: BOX.x1 - BOX.x0, height: BOX.y1 - BOX.y0 }));
  for (const az of [a0, a1]) {
    const y = Y(az).toFixed(1);
    svg.append(svgEl('line', { class: 'rot-stop', x1: BOX.x0, x2: BOX.x1, y1: y, y2: y }));
    svg.append(text(BOX.x0 - 4, Number(y) + 3, `${az}°`, 'rot-tick', 'end'));
  }
  svg.append(text(BOX.x1 + 2, BOX.y0 + 3, `${ranges.el[1]}°`, 'rot-tick', 'start'));
  svg.append(text(BOX.x1 + 2, BOX.y1 + 3, '0°', 'rot-tick', 'start'));
  let daz = '', del = '';
  track.forEach((p, i) => {
    daz += `${i ? 'L' : 'M'}${X(p.t).toFixed(2)},${Y(p.raz).toFixed(2)}`;
    del += `${i ? 'L' : 'M'}${X(p.t).toFixed(2)},${E(p.rel).toFixed(2)}`;
  });
  svg.append(svgEl('path', { class: 'rot-az', d: daz, 'data-samples': String(track.length) }));
  svg.append(svgEl('path', { class: 'rot-el', d: del, 'data-samples': String(track.length) }));
  svg.append(text((BOX.x0 + BOX.x1) / 2, BOX.y1 + 24, `minutes after AOS (${fmtUtc(t0)})`, 'rot-tick'));
  Object.assign(svg.dataset, {
    state: 'drawn', aos: pass.aos, mode: rotator.mode, wrap: String(rotator.wrap_deg), crossesStop: String(rotator.crosses_stop),
  });
  const stop = rotator.crosses_stop ? ', crosses the stop (the command jumps 360°)' : '';
  title.textContent = `Rotator in ${rotator.mode} mode, wrap ${fmt(rotator.wrap_deg, 0)}°${stop}`;
  caption.textContent = `Rotator: ${rotator.mode} mode, azimuth (solid) from ${fmt(track[0].raz, 1)}° to `
    + `${fmt(track[track.length - 1].raz, 1)}° between its stops, elevation (dashed); largest pointing error `
    + `${fmt(rotator.max_pointing_error_deg, 1)}°.`;
}

/** Moves the sky plot's marker of the shown time: `p` is {az, el} or null. */
export function placeSkyNow(p) {
  const e = $('sky-now');
  if (!e) return;
  if (!p) { e.setAttribute('visibility', 'hidden'); return; }
  const [x, y] = skyXY(p.az, p.el);
  e.setAttribute('cx', x.toFixed(2));
  e.setAttribute('cy', y.toFixed(2));
  e.setAttribute('visibility', 'visible');
}

// The Doppler chart's plot area in its viewBox (0 0 420 240).
const BOX = { x0: 62, x1: 410, y0: 12, y1: 200 };

// Round tick steps: 1, 2 or 5 times a power of ten, about `n` ticks over `span`.
function tickStep(span, n) {
  const raw = span / n;
  const p = 10 ** Math.floor(Math.log10(raw));
  return [1, 2, 5, 10].map((k) => k * p).find((s) => s >= raw);
}

/**
 * Draws the Doppler shift of the downlink through `pass` from its `track`
 * (samples with `shift`, Hz), for a downlink at `freqMhz`; without a
 * frequency or a track, says what is missing instead.
 */
export function drawDoppler(pass, track, freqMhz) {
  const svg = $('doppler');
  const title = $('doppler-title');
  const caption = $('doppler-caption');
  svg.replaceChildren(title);
  svg.dataset.state = 'empty';
  if (!pass) { title.textContent = 'Doppler curve: no pass selected'; caption.textContent = ''; return; }
  const pts = (track || []).filter((p) => Number.isFinite(p.shift));
  if (!freqMhz) {
    title.textContent = 'Doppler curve: no downlink frequency';
    caption.textContent = 'Enter a downlink frequency to see the Doppler curve.';
    return;
  }
  if (pts.length < 2) {
    title.textContent = 'Doppler curve: no samples';
    caption.textContent = 'Computing the Doppler curve…';
    return;
  }
  const t0 = pass.aosMs;
  const t1 = pass.losMs > t0 ? pass.losMs : t0 + 1000;
  const maxKhz = Math.max(0.001, ...pts.map((p) => Math.abs(p.shift) / 1000));
  const yStep = tickStep(2 * maxKhz, 6);
  const yMax = Math.ceil(maxKhz / yStep) * yStep;
  const X = (t) => BOX.x0 + ((t - t0) / (t1 - t0)) * (BOX.x1 - BOX.x0);
  const Y = (khz) => BOX.y0 + ((yMax - khz) / (2 * yMax)) * (BOX.y1 - BOX.y0);
  svg.append(svgEl('rect', {
    class: 'dop-frame', x: BOX.x0, y: BOX.y0, width: BOX.x1 - BOX.x0, height: BOX.y1 - BOX.y0,
  }));
  for (let k = -yMax; k <= yMax + yStep / 2; k += yStep) {
    const y = Y(k).toFixed(1);
    svg.append(svgEl('line', { class: Math.abs(k) < yStep / 2 ? 'dop-zero' : 'dop-grid', x1: BOX.x0, x2: BOX.x1, y1: y, y2: y }));
    svg.append(text(BOX.x0 - 4, Number(y) + 3.5, `${k > 0 ? '+' : ''}${Number(k.toPrecision(6))}`, 'dop-tick', 'end'));
  }
  const minutes = (t1 - t0) / 60000;
  const xStep = tickStep(minutes, 6);
  for (let m = 0; m <= minutes + 1e-9; m += xStep) {
    const x = X(t0 + m * 60000).toFixed(1);
    svg.append(svgEl('line', { class: 'dop-grid', x1: x, x2: x, y1: BOX.y0, y2: BOX.y1 }));
    svg.append(text(Number(x), BOX.y1 + 13, String(Number(m.toPrecision(6))), 'dop-tick'));
  }
  svg.append(text((BOX.x0 + BOX.x1) / 2, BOX.y1 + 30, `minutes after AOS (${fmtUtc(t0)})`, 'dop-axis'));
  const ylabel = text(0, 0, 'shift (kHz)', 'dop-axis');
  ylabel.setAttribute('transform', `translate(14,${(BOX.y0 + BOX.y1) / 2}) rotate(-90)`);
  svg.append(ylabel);
  const xt = X(pass.tcaMs).toFixed(1);
  svg.append(svgEl('line', { class: 'dop-tca', x1: xt, x2: xt, y1: BOX.y0, y2: BOX.y1 }));
  svg.append(text(Number(xt) + 3, BOX.y0 + 11, 'TCA', 'dop-tick', 'start'));
  let d = '';
  pts.forEach((p, i) => { d += `${i ? 'L' : 'M'}${X(p.t).toFixed(2)},${Y(p.shift / 1000).toFixed(2)}`; });
  svg.append(svgEl('path', { class: 'doppler-curve', d, 'data-samples': String(pts.length) }));
  svg.append(svgEl('line', { id: 'dop-now', class: 'dop-now', x1: 0, x2: 0, y1: BOX.y0, y2: BOX.y1, visibility: 'hidden' }));
  svg.dataset.state = 'drawn';
  svg.dataset.t0 = String(t0);
  svg.dataset.t1 = String(t1);
  const first = pts[0], last = pts[pts.length - 1];
  title.textContent = `Doppler shift of a ${freqMhz} MHz downlink: ${fmt(first.shift / 1000, 2)} kHz at AOS, `
    + `${fmt(last.shift / 1000, 2)} kHz at LOS`;
  caption.textContent = `Doppler shift of the ${freqMhz} MHz downlink: received ${fmt(first.received / 1e6, 6)} MHz at AOS, `
    + `${fmt(last.received / 1e6, 6)} MHz at LOS (approaching: higher).`;
}

/** Moves the Doppler chart's line of the shown time `t` (ms; hidden outside the pass). */
export function placeDopplerNow(t) {
  const svg = $('doppler');
  const e = $('dop-now');
  if (!e) return;
  const t0 = Number(svg.dataset.t0), t1 = Number(svg.dataset.t1);
  if (!(t >= t0 && t <= t1)) { e.setAttribute('visibility', 'hidden'); return; }
  const x = (BOX.x0 + ((t - t0) / (t1 - t0)) * (BOX.x1 - BOX.x0)).toFixed(1);
  e.setAttribute('x1', x);
  e.setAttribute('x2', x);
  e.setAttribute('visibility', 'visible');
}
