import { defineConfig } from 'vite';

// The pool's workers are module workers (`new Worker(url, { type: 'module' })`): bundled as ES,
// which Vite's default worker format, 'iife', is not (it cannot hold their top-level await).
export default defineConfig({
  worker: { format: 'es' },
  build: { target: 'es2022' },
});
