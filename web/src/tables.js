// The run's tables: the steady metrics of A and B side by side, the energy audit as bars, and
// the per-blow table, each from the core's output declarations.
import { el, formatted } from './format.js';

export function metricsTable(node, outputs, a, b) {
  const head = el('tr', {}, el('th', { text: 'metric' }), el('th', { text: 'unit' }), el('th', { text: 'A' }),
    b ? el('th', { text: 'B' }) : null, b ? el('th', { text: 'B - A' }) : null);
  const rows = outputs.summary.map((o) => {
    const va = a ? a.metrics[o.key] : null;
    const vb = b ? b.metrics[o.key] : null;
    const rel = va && vb !== null && vb !== undefined ? `${(((vb - va) / Math.abs(va)) * 100).toFixed(1)} %` : '';
    return el('tr', { 'data-key': o.key, title: o.description }, el('td', { text: o.label }), el('td', { text: o.display_unit }),
      el('td', { class: 'num', text: formatted(va, o.format) }), b ? el('td', { class: 'num', text: formatted(vb, o.format) }) : null,
      b ? el('td', { class: 'num', text: rel }) : null);
  });
  const balance = (r) => (r ? formatted(r.metrics.energy_balance_error, '{:.4f}') : '');
  rows.push(el('tr', { 'data-key': 'energy_balance_error' }, el('td', { text: 'energy balance error' }), el('td', { text: '' }),
    el('td', { class: 'num', text: balance(a) }), b ? el('td', { class: 'num', text: balance(b) }) : null, b ? el('td') : null));
  node.replaceChildren(el('thead', {}, head), el('tbody', {}, ...rows));
}

export function steadyLine(run) {
  const m = run.metrics;
  const state = m.steady_state ? `steady over the last ${m.steady_blows} of ${m.blows} blows`
    : `NOT steady after ${m.simulated_s.toFixed(2)} s: averages of the last ${Math.min(8, m.blows)} blows`;
  return `${m.parameter_set}: ${m.simulated_s.toFixed(2)} s simulated in ${m.wall_time_s.toFixed(2)} s; ${state}`;
}

// The audit over the averaged blows (the whole run without a steady state): each term's share
// of the hydraulic input as a bar.
export function auditBars(node, outputs, run, label) {
  const a = run.audit_steady || run.audit_run;
  const meaning = new Map(outputs.energy.map(([k, , d]) => [k, d]));
  const terms = [['delivered to the tool', a.tool_J, 'tool']];
  for (const [k, v] of Object.entries(a.losses)) terms.push([k, v, 'loss']);
  for (const [k, v] of Object.entries(a.storage)) terms.push([k, v, 'storage']);
  terms.push(['residual', a.residual_J, 'residual']);
  const rows = terms.map(([name, joules, kind]) => {
    const share = a.input_J ? joules / a.input_J : 0;
    return el('tr', { title: meaning.get(name) || kind },
      el('td', { text: name.replaceAll('_', ' ') }), el('td', { class: 'num', text: joules.toFixed(1) }),
      el('td', { class: 'num', text: `${(share * 100).toFixed(1)} %` }),
      el('td', { class: 'barcell' }, el('div', { class: `bar ${kind}`, style: `width:${Math.min(100, Math.abs(share) * 100).toFixed(1)}%` })));
  });
  const span = `${a.start_s.toFixed(3)}-${a.end_s.toFixed(3)} s`;
  node.replaceChildren(el('caption', { text: `${label}: energy audit, ${span}: input ${a.input_J.toFixed(1)} J, closure error ${a.closure_error.toExponential(1)}` }),
    el('thead', {}, el('tr', {}, el('th', { text: 'term' }), el('th', { text: 'J' }), el('th', { text: 'of input' }), el('th'))),
    el('tbody', {}, ...rows));
}

export function blowTable(node, outputs, run) {
  const fields = outputs.blow;
  const head = el('tr', {}, ...fields.map((f) => el('th', { title: f.description, text: f.display_unit ? `${f.label} [${f.display_unit}]` : f.label })));
  const first = run.steady_first_blow;
  const rows = run.blows.map((row, i) => el('tr', { class: first !== null && i >= first ? 'steady' : '' },
    ...fields.map((f, j) => el('td', { class: 'num', text: formatted(row[j] * f.factor, f.format) }))));
  node.replaceChildren(el('thead', {}, head), el('tbody', {}, ...rows));
}
