// The parameter controls: the ones a designer changes most, each with its unit, range and
// provenance from the declarations, and every parameter in a searchable table. A value is
// typed as on the CLI: a bare number in the display unit, or with a unit ("3.05 cm").
import { el } from './format.js';

// by canonical name; a name the core no longer declares is left out, new ones are in the table
export const KEY_PARAMETERS = [
  'return_signal_position_m', 'hp_precharge_Pa', 'pump_flow_m3_s', 'relief_pressure_Pa',
  'front_collar_diameter_m', 'front_rod_diameter_m', 'rear_collar_diameter_m', 'rear_rod_diameter_m',
  'piston_mass_kg', 'spool_mass_kg', 'max_stroke_m', 'passage_diameter_m', 'passage_length_m',
  'rock_stiffness_N_m', 'valve_topology', 'contact_model',
];

// The key a change is given under and its text: a symbol takes the display unit's bare number;
// a name without a symbol gets the display unit written out, as `--set NAME='150 L/min'`.
export function changeFor(spec, typed) {
  const text = typed.trim();
  if (spec.options.length || spec.symbol) return [spec.symbol && !spec.options.length ? spec.symbol : spec.name, text];
  const bare = text !== '' && !Number.isNaN(Number(text));
  return [spec.name, bare && spec.display_unit ? `${text} ${spec.display_unit}` : text];
}

function range(spec) {
  if (spec.options.length) return spec.options.join(' | ');
  const lo = spec.min_exclusive ? '(' : '[';
  const n = (x) => Number(x.toPrecision(6)).toString();
  return `${lo}${n(spec.display_min)}, ${n(spec.display_max)}] ${spec.display_unit}`.trim();
}

function input(spec, id, onCommit) {
  if (spec.options.length) {
    const select = el('select', { id, 'data-param': spec.name, onchange: () => onCommit(spec, select.value) },
      ...spec.options.map((o) => el('option', { value: o, text: o })));
    return select;
  }
  const box = el('input', { id, type: 'text', inputmode: 'decimal', spellcheck: 'false', 'data-param': spec.name, autocomplete: 'off' });
  box.addEventListener('change', () => onCommit(spec, box.value));
  box.addEventListener('keydown', (e) => { if (e.key === 'Enter') box.blur(); });
  return box;
}

export class Controls {
  constructor(specs, keyRoot, tableRoot, searchBox, onCommit) {
    this.specs = specs;
    this.inputs = new Map(); // name -> [input elements]
    this.errors = new Map(); // name -> [error elements]
    this.provenance = new Map();
    const add = (map, name, node) => map.set(name, [...(map.get(name) || []), node]);
    for (const name of KEY_PARAMETERS) {
      const spec = specs.find((s) => s.name === name);
      if (!spec) continue;
      const box = input(spec, `control-${name}`, onCommit);
      const error = el('div', { class: 'error', id: `error-${name}`, role: 'alert' });
      const prov = el('span', { class: 'provenance' });
      add(this.inputs, name, box);
      add(this.errors, name, error);
      add(this.provenance, name, prov);
      keyRoot.append(el('div', { class: 'control', 'data-param': name },
        el('label', { for: box.id, title: `${spec.name}: ${spec.description}` },
          el('span', { class: 'symbol', text: spec.symbol || spec.name.replace(/_(m|Pa|kg|m3_s|N_m)$/, '').replaceAll('_', ' ') }),
          el('span', { class: 'meaning', text: spec.description })),
        el('div', { class: 'field' }, box, el('span', { class: 'unit', text: spec.display_unit })),
        el('div', { class: 'range', text: range(spec) }), prov, error));
    }
    const body = tableRoot.querySelector('tbody');
    for (const spec of specs) {
      const box = input(spec, `table-${spec.name}`, onCommit);
      const error = el('div', { class: 'error', role: 'alert' });
      const prov = el('span', { class: 'provenance' });
      add(this.inputs, spec.name, box);
      add(this.errors, spec.name, error);
      add(this.provenance, spec.name, prov);
      const row = el('tr', { 'data-param': spec.name, 'data-search': `${spec.name} ${spec.symbol} ${spec.group} ${spec.description}`.toLowerCase() },
        el('td', {}, el('code', { text: spec.name }), el('div', { class: 'meaning', text: spec.description })),
        el('td', { text: spec.symbol }), el('td', {}, box, error), el('td', { text: spec.display_unit }),
        el('td', { class: 'range', text: range(spec) }), el('td', {}, prov), el('td', { text: spec.group }));
      body.append(row);
    }
    searchBox.addEventListener('input', () => {
      const words = searchBox.value.toLowerCase().split(/\s+/).filter(Boolean);
      for (const row of body.rows) row.hidden = !words.every((w) => row.dataset.search.includes(w));
    });
  }

  // Shows the drill's values (its entries) in every control, clearing the errors.
  show(entries) {
    for (const e of entries) {
      for (const box of this.inputs.get(e.name) || []) box.value = e.display;
      for (const p of this.provenance.get(e.name) || []) {
        p.textContent = e.provenance;
        p.className = `provenance ${e.provenance}`;
        p.title = e.note || e.provenance;
      }
      for (const err of this.errors.get(e.name) || []) err.textContent = '';
    }
    for (const box of document.querySelectorAll('.refused')) box.classList.remove('refused');
  }

  // A refused value: its message at the control it was typed in (and at the other control of
  // the same parameter).
  refuse(name, message) {
    for (const err of this.errors.get(name) || []) err.textContent = message;
    for (const box of this.inputs.get(name) || []) box.classList.add('refused');
  }
}
