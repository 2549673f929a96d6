// The explorer: the drill of a built-in set or a drill file, changed at its controls, run in a
// Web Worker, its curves and tables shown beside a comparison run; the state in the URL.
import init, { ExplorerDrill, known_units, output_specs, parameter_specs, quantity, set_builtin_sets } from '../pkg/rockdrill_wasm.js';
import { changeFor, Controls } from './controls.js';
import { download, seriesCsv, safeName } from './files.js';
import { el } from './format.js';
import { Plots } from './plots.js';
import { Runner } from './runner.js';
import { emptyDrill, fromUrl, toUrl, withChange } from './state.js';
import { auditBars, blowTable, metricsTable, steadyLine } from './tables.js';

const WASM_URL = new URL('./rockdrill_wasm_bg.wasm', import.meta.url);
const $ = (id) => document.getElementById(id);

function drillOf(d) {
  let drill = d.file ? ExplorerDrill.from_file(d.file, d.fileName) : ExplorerDrill.builtin(d.set);
  if (d.changes.length) drill = drill.with_changes(d.changes, null);
  return drill;
}

// The run's options: a series fine enough for the plots (at most 1e5 rows), the gauge of wave
// blows for runs of at most 5 s (it keeps every blow's trace).
function runOptions(duration) {
  return { duration_s: duration, output_interval_s: Math.max(1e-4, duration / 1e5), record_gauge: duration <= 5 };
}

async function boot() {
  const sets = await (await fetch(new URL('./sets.json', import.meta.url))).json();
  // compiled once: the page and every run's worker instantiate this module
  const wasm = await WebAssembly.compileStreaming(fetch(WASM_URL));
  await init({ module_or_path: wasm });
  set_builtin_sets(sets);
  // for tests and scripts: the drill's rules and messages as the page checks them
  window.rockdrillExplorer = { ExplorerDrill, known_units, parameter_specs, output_specs, quantity };
  const specs = parameter_specs();
  const outputs = output_specs();
  const builtins = Object.keys(sets);
  const canonical = new Map();
  for (const s of specs) {
    canonical.set(s.name, s.name);
    if (s.symbol) canonical.set(s.symbol, s.name);
  }
  const blowTime = outputs.blow.findIndex((f) => f.key === 'time');
  const state = fromUrl(window.location.search, builtins);
  const results = { a: null, b: null };
  const runners = { a: new Runner(wasm, sets), b: new Runner(wasm, sets) };
  const plots = new Plots($('plots'));
  const notices = $('notices');
  const notice = (text) => notices.append(el('li', { text }));

  const controls = new Controls(specs, $('key-controls'), $('all-parameters'), $('search'), commit);
  $('set').replaceChildren(...builtins.map((n) => el('option', { value: n, text: n })));

  // The link's changes, each checked as a control checks it: a refused one is shown at its
  // control (once the controls show the drill) and left out.
  const refused = [];
  function accept(slot) {
    const d = state[slot];
    if (d.unknownSet) {
      notice(`set = '${d.unknownSet}' (in the link): is not a built-in set (${builtins.join(', ')}); showing 'reference'`);
      d.unknownSet = null;
      d.set = 'reference';
    }
    const kept = [];
    for (const change of d.changes) {
      try {
        drillOf({ ...d, changes: [...kept, change] });
        kept.push(change);
      } catch (e) {
        const where = slot === 'a' ? 'in the link' : 'in the link, comparison B';
        if (slot === 'a' && canonical.has(e.name)) refused.push([canonical.get(e.name), `${e.message} (${where}: left out)`]);
        else notice(`${e.message} (${where}: left out)`);
      }
    }
    d.changes = kept;
  }

  function showDrill() {
    const drill = drillOf(state.a);
    controls.show(drill.entries());
    $('set').value = state.a.file ? '' : state.a.set;
    $('drill-name').textContent = drill.source;
    $('duration').value = state.duration;
    $('compare-clear').disabled = !state.b;
    window.history.replaceState(null, '', toUrl(state));
    return drill;
  }

  function render() {
    const a = results.a;
    metricsTable($('metrics'), outputs, a, results.b);
    if (!a) return;
    $('status-a').textContent = steadyLine(a) + (a.metrics.warnings.length ? ` (warning: ${a.metrics.warnings.join('; ')})` : '');
    $('status-b').textContent = results.b ? `B: ${steadyLine(results.b)}` : '';
    plots.draw(results, blowTime, a.params);
    auditBars($('audit-a'), outputs, a, 'A');
    if (results.b) auditBars($('audit-b'), outputs, results.b, 'B'); else $('audit-b').replaceChildren();
    blowTable($('blows'), outputs, a);
    $('metrics-json').textContent = JSON.stringify(a.metrics);
  }

  // #metrics-json holds A's metrics; its data-runs and data-runs-b count the finished runs
  function counted(slot) {
    const out = $('metrics-json');
    const key = slot === 'a' ? 'runs' : 'runsB';
    out.dataset[key] = String(Number(out.dataset[key] || 0) + 1);
  }

  function run(slot) {
    const d = state[slot];
    if (!d) return;
    let duration;
    try {
      duration = quantity('duration', state.duration, 's', 's');
    } catch (e) {
      $('error-duration').textContent = e.message;
      return;
    }
    $('error-duration').textContent = '';
    $('run-error').textContent = '';
    // the drill as run (the signal holes the control chamber plot marks)
    const params = Object.fromEntries(drillOf(d).entries().map((e) => [e.name, e.value]));
    const bar = $(`progress-${slot}`);
    bar.hidden = false;
    bar.value = 0;
    bar.max = duration;
    document.body.dataset[`running${slot.toUpperCase()}`] = 'yes';
    const finish = () => { bar.hidden = true; delete document.body.dataset[`running${slot.toUpperCase()}`]; };
    runners[slot].run(d, runOptions(duration), {
      onProgress: (t) => { bar.value = t; },
      onDone: (result) => { finish(); results[slot] = { ...result, params }; render(); counted(slot); },
      onError: (e) => {
        finish();
        if (e.name === 'duration') $('error-duration').textContent = e.message;
        else $('run-error').textContent = `${slot.toUpperCase()}: ${e.message}`;
      },
    });
  }

  function commit(spec, typed) {
    const [key, text] = changeFor(spec, typed);
    const changes = withChange(state.a.changes, key, text, (k) => canonical.get(k) === spec.name);
    try {
      drillOf({ ...state.a, changes });
    } catch (e) {
      controls.refuse(spec.name, e.message);
      return;
    }
    state.a.changes = changes;
    showDrill();
    run('a');
  }

  $('set').addEventListener('change', () => {
    state.a = emptyDrill($('set').value);
    showDrill();
    run('a');
  });
  $('duration').addEventListener('change', () => {
    state.duration = $('duration').value.trim();
    showDrill();
    run('a');
    run('b');
  });
  $('run').addEventListener('click', () => { run('a'); run('b'); });
  $('cancel').addEventListener('click', () => {
    for (const slot of ['a', 'b']) {
      runners[slot].cancel();
      $(`progress-${slot}`).hidden = true;
      delete document.body.dataset[`running${slot.toUpperCase()}`];
    }
    $('run-error').textContent = 'cancelled';
  });
  $('open-file').addEventListener('change', async () => {
    const file = $('open-file').files[0];
    if (!file) return;
    const text = await file.text();
    try {
      ExplorerDrill.from_file(text, file.name);
    } catch (e) {
      $('file-error').textContent = e.message;
      return;
    }
    $('file-error').textContent = '';
    state.a = { set: state.a.set, file: text, fileName: file.name, changes: [] };
    notice(`opened ${file.name}: a link carries the built-in sets and changes, not an opened file`);
    showDrill();
    run('a');
  });
  $('compare-keep').addEventListener('click', () => {
    state.b = structuredClone(state.a);
    results.b = results.a;
    showDrill();
    render();
  });
  $('compare-clear').addEventListener('click', () => {
    state.b = null;
    results.b = null;
    runners.b.cancel();
    showDrill();
    render();
  });
  $('export-toml').addEventListener('click', () => {
    const drill = drillOf(state.a);
    download(`${safeName(drill.name)}.toml`, drill.to_toml(), 'application/toml');
  });
  $('export-csv').addEventListener('click', () => {
    if (results.a) download(`${safeName(results.a.metrics.parameter_set)}-series.csv`, seriesCsv(results.a.series), 'text/csv');
  });
  $('copy-link').addEventListener('click', () => navigator.clipboard?.writeText(window.location.href));

  accept('a');
  if (state.b) accept('b');
  showDrill();
  for (const [name, message] of refused) controls.refuse(name, message);
  run('a');
  run('b');
}

boot().catch((e) => {
  document.getElementById('run-error').textContent = `the explorer could not start: ${e.message || e}`;
});
