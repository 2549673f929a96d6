// One Web Worker per run slot (A, B): a new run in a slot ends the one under way there (the
// worker is ended and a fresh one started, which loses nothing: its run was to be thrown away).
const WORKER_URL = new URL('./worker.js', import.meta.url);

export class Runner {
  // wasm: the compiled WebAssembly.Module (a worker takes it as it is, without compiling again)
  constructor(wasm, sets) {
    this.wasm = wasm;
    this.sets = sets;
    this.worker = null;
    this.runId = 0;
  }

  start() {
    const worker = new Worker(WORKER_URL, { type: 'module' });
    worker.postMessage({ type: 'init', wasm: this.wasm, sets: this.sets });
    this.worker = worker;
  }

  cancel() {
    if (this.worker) this.worker.terminate();
    this.worker = null;
    this.runId += 1;
  }

  // drill: {set, file, fileName, changes}; options: the core's run options.
  run(drill, options, { onProgress, onDone, onError }) {
    this.cancel();
    this.start();
    const id = this.runId;
    this.worker.onmessage = ({ data: msg }) => {
      if (msg.id !== id || id !== this.runId) return;
      if (msg.type === 'progress') onProgress(msg.t);
      else if (msg.type === 'done') onDone(msg.result);
      else if (msg.type === 'error') onError(msg.error);
    };
    this.worker.onerror = (e) => {
      if (id === this.runId) onError({ kind: 'internal', message: `the run's worker failed: ${e.message || e}` });
    };
    this.worker.postMessage({ type: 'run', id, drill, options });
  }
}
