// Renders the reports the page links to (core/docs/*.md) into www/docs/*.html with
// marked: UTF-8, the figures inline, links between reports pointing at their HTML,
// links to other files of the repository shown as their paths, headings with GitHub's
// anchors (a section link that names no heading stops the build). Their asset folders
// (plots, CSVs) are copied beside them by build.sh.
// Usage: node web/docs.mjs SRC_DIR OUT_DIR
import { marked } from 'marked';
import fs from 'node:fs';
import path from 'node:path';

const [src, out] = process.argv.slice(2);
if (!src || !out) {
  console.error('usage: node web/docs.mjs SRC_DIR OUT_DIR');
  process.exit(2);
}
fs.mkdirSync(out, { recursive: true });
const docs = fs.readdirSync(src).filter((f) => f.endsWith('.md'));
const rendered = new Set(docs);

const escape = (s) => s.replace(/[&<>"]/g, (c) => ({ '&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;' })[c]);

// Links: another report → its page; a file beside the reports (a plot, a CSV, an
// asset folder) → as it is; anything else in the repository → its path, as code.
const renderer = new marked.Renderer();
const link = renderer.link.bind(renderer);
renderer.link = function (token) {
  const href = token.href || '';
  if (/^[a-z]+:/i.test(href) || href.startsWith('#')) return link(token);
  const [file, anchor] = href.split('#');
  if (rendered.has(file)) {
    return link({ ...token, href: file.replace(/\.md$/, '.html') + (anchor ? `#${anchor}` : '') });
  }
  if (!file.startsWith('..') && fs.existsSync(path.join(src, file))) return link(token);
  return `<span title="in the repository: core/docs/${escape(href)}">${this.parser.parseInline(token.tokens)}</span>`;
};

// Headings get GitHub's anchors (lower case, punctuation dropped, spaces as hyphens,
// a repeat numbered), so a link to a section works here as it does on GitHub.
const plain = (html) => html.replace(/<[^>]*>/g, '')
  .replace(/&(amp|lt|gt|quot|#39);/g, (_, e) => ({ amp: '&', lt: '<', gt: '>', quot: '"', '#39': "'" })[e]);
let slugs = new Map();
const heading = renderer.heading.bind(renderer);
renderer.heading = function (token) {
  const base = plain(this.parser.parseInline(token.tokens)).toLowerCase()
    .replace(/[^\p{L}\p{N}\p{M}\- _]/gu, '').replace(/ /g, '-');
  const n = slugs.get(base) || 0;
  slugs.set(base, n + 1);
  const id = n ? `${base}-${n}` : base;
  return heading(token).replace(/^<h(\d)>/, `<h$1 id="${escape(id)}">`);
};

// Every section link (`#x` in a report, `other.md#x`) must name a heading of its
// page: the build stops on one that does not.
const ids = new Map();
const wanted = [];
for (const name of docs) {
  const text = fs.readFileSync(path.join(src, name), 'utf8');
  slugs = new Map();
  const title = (text.match(/^#\s+(.*)$/m) || [null, name])[1];
  const tokens = marked.lexer(text, { gfm: true });
  marked.walkTokens(tokens, (t) => {
    if (t.type !== 'link' || /^[a-z]+:/i.test(t.href)) return;
    const [file, anchor] = t.href.split('#');
    if (anchor !== undefined && (file === '' || rendered.has(file))) wanted.push([name, file || name, anchor]);
  });
  const body = marked.parser(tokens, { renderer, gfm: true });
  const html = `<!doctype html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>${escape(title)} — tetherdem</title>
<style>
  body { font: 16px/1.5 system-ui, sans-serif; max-width: 58rem; margin: 2rem auto; padding: 0 1rem; color: #1d1d1f; }
  table { border-collapse: collapse; margin: 1rem 0; font-size: 0.9rem; display: block; overflow-x: auto; }
  th, td { border: 1px solid #ccc; padding: 0.25rem 0.5rem; text-align: left; }
  th { background: #f3f3f3; }
  code, pre { font-family: ui-monospace, monospace; font-size: 0.9em; background: #f5f5f5; }
  pre { padding: 0.75rem; overflow-x: auto; }
  img { max-width: 100%; }
  nav { margin-bottom: 1.5rem; font-size: 0.9rem; }
</style>
</head>
<body>
<nav><a href="../index.html">← back to the demo</a></nav>
${body}
</body>
</html>
`;
  fs.writeFileSync(path.join(out, name.replace(/\.md$/, '.html')), html);
  ids.set(name, new Set([...body.matchAll(/<h\d id="([^"]*)"/g)].map((m) => m[1])));
}
const broken = wanted.filter(([, file, anchor]) => !ids.get(file).has(anchor));
for (const [name, file, anchor] of broken) console.error(`${name}: a link to ${file}#${anchor}, which has no such section`);
if (broken.length) process.exit(1);
console.log(`rendered ${docs.length} reports into ${out} (${wanted.length} section links, all found)`);
