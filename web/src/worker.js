// The run, off the page's thread: builds the drill from the same set or file and changes the
// page checked, simulates it and posts progress and the result (its big arrays transferred).
// The page cancels a run by ending this worker.
import init, { ExplorerDrill, set_builtin_sets, last_panic } from '../pkg/rockdrill_wasm.js';

let ready = null;
const PROGRESS_EVERY_MS = 100;

function failure(e) {
  if (e instanceof WebAssembly.RuntimeError) return { kind: 'internal', message: `internal error: ${last_panic() || e.message}` };
  if (e && typeof e === 'object' && e.kind) return e;
  return { kind: 'internal', message: `internal error: ${e}` };
}

function transferables(r) {
  const list = [];
  if (r.series) list.push(r.series.time.buffer, r.series.values.buffer);
  if (r.gauge) for (const k of ['time_s', 'force_N', 'incident_N', 'reflected_N']) list.push(r.gauge[k].buffer);
  return list;
}

self.onmessage = async ({ data: msg }) => {
  if (msg.type === 'init') {
    ready = init({ module_or_path: msg.wasm }).then(() => set_builtin_sets(msg.sets));
    await ready;
    self.postMessage({ type: 'ready' });
    return;
  }
  if (msg.type !== 'run') return;
  await ready;
  const { id, drill, options } = msg;
  try {
    let d = drill.file ? ExplorerDrill.from_file(drill.file, drill.fileName) : ExplorerDrill.builtin(drill.set);
    if (drill.changes.length) d = d.with_changes(drill.changes, null);
    let shown = 0;
    const result = d.simulate(options, (t) => {
      const now = performance.now();
      if (now - shown > PROGRESS_EVERY_MS) {
        shown = now;
        self.postMessage({ type: 'progress', id, t });
      }
      return true;
    });
    self.postMessage({ type: 'done', id, result }, transferables(result));
  } catch (e) {
    self.postMessage({ type: 'error', id, error: failure(e) });
  }
};
