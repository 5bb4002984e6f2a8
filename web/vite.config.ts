// Vite 7 build of the hooke page. The wasm module comes from the emscripten build folder
// (build-wasm/wasm/hooke_wasm.mjs + .wasm); HOOKE_WASM_DIR overrides where it is.
import { defineConfig } from 'vite';
import { resolve } from 'node:path';

const root = resolve(__dirname, '..');
const wasmDir = process.env.HOOKE_WASM_DIR ?? resolve(root, 'build-wasm/wasm');
const outDir = process.env.HOOKE_SITE_DIR ?? resolve(root, 'build-wasm/site');
// HOOKE_LESSONS_DIR: bundle another lessons folder (default: the repository's lessons/).
const lessonsDir = process.env.HOOKE_LESSONS_DIR ?? resolve(root, 'lessons');

export default defineConfig({
  base: './',  // relative URLs: the built folder works from any static server path
  resolve: { alias: { '@wasm': wasmDir, '@lessons': lessonsDir } },
  server: { fs: { allow: [root, wasmDir, lessonsDir] } },
  worker: { format: 'es' },
  build: { outDir, emptyOutDir: true, target: 'es2022', chunkSizeWarningLimit: 2000 },
});
