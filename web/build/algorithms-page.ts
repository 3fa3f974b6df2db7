// The project's algorithm notes (docs/algorithms.md) as a page of the site, so the page's
// explanations can link to their sections: rendered at build time (and on request by the dev
// server) to algorithms.html, each numbered section "## N. Title" given the id "sN".
import fs from 'node:fs';
import MarkdownIt from 'markdown-it';
import type { Plugin } from 'vite';

/** The notes as a whole HTML page. */
export function algorithmsHtml(markdown: string): string {
  const md = new MarkdownIt({ html: false, linkify: false, typographer: false });
  md.core.ruler.push('section_ids', (state) => {
    const tokens = state.tokens;
    for (let i = 0; i + 1 < tokens.length; i++) {
      const open = tokens[i]!;
      if (open.type !== 'heading_open') continue;
      const number = /^(\d+)\.\s/.exec(tokens[i + 1]!.content)?.[1];
      if (number) open.attrSet('id', `s${number}`);
    }
  });
  return `<!doctype html>
<html lang="en">
  <head>
    <meta charset="UTF-8" />
    <meta name="viewport" content="width=device-width, initial-scale=1.0" />
    <title>walkreach: the algorithms, as implemented</title>
    <style>
      body { font: 15px/1.55 system-ui, sans-serif; max-width: 52rem; margin: 2rem auto; padding: 0 1rem; color: #1d2330; }
      code, pre { font-family: ui-monospace, monospace; font-size: 13px; background: #f2f4f7; }
      pre { padding: 0.7rem; overflow-x: auto; }
      table { border-collapse: collapse; } td, th { border: 1px solid #d5dae2; padding: 0.2rem 0.5rem; }
      h2 { margin-top: 2.2rem; border-top: 1px solid #e3e6eb; padding-top: 1rem; }
      :target { background: #fff7d6; }
    </style>
  </head>
  <body>
    <p><a href="./">← back to walkreach</a></p>
${md.render(markdown)}
  </body>
</html>
`;
}

/** Emits algorithms.html from `source` in the build, and serves it in development. */
export function algorithmsPage(source: string): Plugin {
  const page = (): string => algorithmsHtml(fs.readFileSync(source, 'utf8'));
  return {
    name: 'walkreach-algorithms-page',
    configureServer(server) {
      server.middlewares.use('/algorithms.html', (_req, res) => {
        res.setHeader('Content-Type', 'text/html; charset=utf-8');
        res.end(page());
      });
    },
    generateBundle() {
      this.emitFile({ type: 'asset', fileName: 'algorithms.html', source: page() });
    },
  };
}
