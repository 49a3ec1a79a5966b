import { defineConfig } from 'vite';

// A module worker (`new Worker(url, { type: 'module' })`) is bundled as ES too: Vite's default
// worker format, 'iife', cannot hold the worker's top-level await.
export default defineConfig({
  worker: { format: 'es' },
  build: { target: 'es2022' },
});
