// The error boxes: an API problem document (RFC 9457) shown next to the input
// it is about, a TLE error with its line and columns and a caret under them, a
// link that selects them in the text; and the page's own checks of the form.

import { $, h } from './dom.js';

const FIELD_NAMES = {
  '/start': 'Time (UTC)', '/time': 'Time (UTC)', '/min_elevation_deg': 'Elevation mask',
  '/model': 'Model', '/earth': 'Earth', '/strict': 'strict', '/target': 'Target',
};

export function clearProblems() {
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

export function showProblem(problem) {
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

export function showLocalError(message, fieldId) {
  const box = $('form-error');
  box.replaceChildren(h('div', { class: 'title', text: 'Check the form' }), h('div', { text: message }));
  box.hidden = false;
  if (fieldId) $(fieldId).setAttribute('aria-invalid', 'true');
}
