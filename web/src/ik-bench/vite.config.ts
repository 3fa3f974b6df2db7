// Vite build of the IK benchmark page (FABRIK vs three.js CCDIKSolver), apart from the main
// page's build: `npm run bench:ik` builds it into dist/ik-bench/ (after `npm run build`,
// whose emptyOutDir would remove it), where `vite preview` serves it at /ik-bench/.
// The page fetches the default library's clips/walker.asf, so public/ is copied beside it.
import { fileURLToPath } from 'node:url';
import { defineConfig } from 'vite';

const here = (p: string): string => fileURLToPath(new URL(p, import.meta.url));

export default defineConfig({
  root: here('./'),
  publicDir: here('../../../public'),
  base: './',
  build: {
    outDir: here('../../../dist/ik-bench'),
    emptyOutDir: true,
    target: 'es2022',
    // One page with three.js in it (about 540 KB minified), built for a benchmark only.
    chunkSizeWarningLimit: 700,
  },
  preview: { host: '127.0.0.1', port: 4173, strictPort: true },
});
