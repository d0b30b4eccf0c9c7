// Pieces several views share: state badges, problem boxes.

import { h } from './dom.js';

const TERMINAL = new Set(['succeeded', 'failed', 'cancelled', 'interrupted']);

export function isTerminal(state) {
  return TERMINAL.has(state);
}

export function stateBadge(state) {
  return h('span', { class: `badge state-${state}`, dataset: { role: 'state' } }, state);
}

/** An ApiError (or any error) as the server's problem: title, detail and the fields it names. */
export function problemBox(error, { onClose } = {}) {
  const p = error?.problem ?? { title: 'Error', detail: String(error?.message ?? error) };
  return h('div', { class: 'problem', role: 'alert', dataset: { status: p.status ?? '' } },
    h('strong', {}, p.status ? `${p.title} (${p.status})` : p.title),
    p.detail ? h('div', { dataset: { role: 'problem-detail' } }, p.detail) : null,
    p.errors?.length ? h('ul', {}, p.errors.map((e) => h('li', {}, h('code', {}, e.field), ': ', e.reason))) : null,
    onClose ? h('button', { class: 'link', onclick: onClose, 'aria-label': 'dismiss' }, '×') : null);
}
