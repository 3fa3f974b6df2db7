// Vite build of the walkreach page.
//
// The page lives in web/, static data (the default clip library) in the repository's public/
// folder, the build goes to dist/. `root` resolves against the working directory, not this file,
// so every path is made absolute here.
import { fileURLToPath } from 'node:url';
import { defineConfig } from 'vite';
import { algorithmsPage } from './web/build/algorithms-page.ts';

const here = (p: string): string => fileURLToPath(new URL(p, import.meta.url));

export default defineConfig({
  root: here('./web'),
  // docs/algorithms.md as algorithms.html: the page's explanations link to its sections.
  plugins: [algorithmsPage(here('./docs/algorithms.md'))],
  publicDir: here('./public'),
  // Relative asset URLs: the built page works from any sub-path of its origin.
  base: './',
  build: {
    outDir: here('./dist'),
    emptyOutDir: true,
    target: 'es2022',
    rolldownOptions: {
      output: {
        // three.js is ~540 KB minified: keep it in its own long-cached chunk rather than
        // raising the size warning for the app chunk.
        codeSplitting: {
          groups: [{ name: 'three', test: /[\\/]node_modules[\\/]three[\\/]/ }],
        },
      },
    },
    // The three chunk alone is ~540 KB (about 135 KB gzipped); it is split out above, and this
    // limit is raised knowingly so that the split chunk does not warn on every build.
    chunkSizeWarningLimit: 600,
  },
  // The worker imports the wasm-bindgen ES module: it must be bundled as an ES module worker.
  worker: { format: 'es' },
  server: { host: '127.0.0.1', port: 5173 },
  preview: { host: '127.0.0.1', port: 4173, strictPort: true },
});
