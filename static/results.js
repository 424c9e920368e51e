// The result panels: the satellite's elements and position at the shown time,
// and the attitude solution for the target (or why there is none).

import { $, h } from './dom.js';
import { fmt, fmtLat, fmtLon, fmtSmall, fmtUtc, parseTime } from './format.js';
import { currentTime, state } from './state.js';

function kv(dl, rows) {
  dl.replaceChildren();
  for (const [k, v] of rows) dl.append(h('dt', { text: k }), h('dd', { text: v }));
}

export function renderSatInfo(pos) {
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

export function renderAttitude() {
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

export function renderAttitudeProblem(problem) {
  const box = $('attitude');
  delete box.dataset.visible;
  box.replaceChildren(h('div', { class: 'problem' },
    h('div', { class: 'title', text: problem.title || 'Error' }), h('div', { text: problem.detail })));
}
