// Builds the explorer's static site into dist/: the page and its worker bundled by esbuild
// (uPlot and wasm-bindgen's glue from pkg/ inside; nothing is fetched from elsewhere at run
// time), the styles, and the core's .wasm. `rockdrill explore` adds sets.json, the built-in sets.
import { build } from 'esbuild';
import { copyFileSync, mkdirSync, readFileSync, rmSync, writeFileSync } from 'node:fs';

const out = 'dist';
rmSync(out, { recursive: true, force: true });
mkdirSync(out);
await build({
  entryPoints: { app: 'src/main.js', worker: 'src/worker.js' },
  bundle: true, format: 'esm', minify: true, sourcemap: false, target: 'es2022', outdir: out, logLevel: 'warning',
});
writeFileSync(`${out}/app.css`, readFileSync('node_modules/uplot/dist/uPlot.min.css', 'utf8') + readFileSync('style.css', 'utf8'));
copyFileSync('index.html', `${out}/index.html`);
copyFileSync('pkg/rockdrill_wasm_bg.wasm', `${out}/rockdrill_wasm_bg.wasm`);
