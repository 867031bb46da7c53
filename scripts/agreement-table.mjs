// Prints the measured agreement of every render comparison with the CPU reference, per comparison
// key and engine, from the agreement.jsonl files the render tests write (scripts/save-render-plugin.mjs):
// the worst clean mean and outlier count (the basis of test/render/support/tolerance.ts) and, for the
// injected defects, the closest any of them came to the bound. Run the render suite in the engines
// first (it empties each engine's folder); to measure comparisons that do not pass yet, run it in a
// copy of the tree with `MEASURING = true` in test/render/support/tolerance.ts (nothing asserted,
// everything recorded). Then:
//   node scripts/agreement-table.mjs            # $BVV_RENDER_OUT or <tmp>/bvv-renders
//   node scripts/agreement-table.mjs <folder>
//   node scripts/agreement-table.mjs --ts        # the MEASURED entries of tolerance.ts
import { existsSync, readdirSync, readFileSync } from 'node:fs';
import { join } from 'node:path';
import { RENDER_OUT } from './save-render-plugin.mjs';

const asTs = process.argv.includes('--ts');
const root = process.argv.slice(2).find((a) => !a.startsWith('--')) ?? RENDER_OUT;
const ENGINES = readdirSync(root).filter((e) => existsSync(join(root, e, 'agreement.jsonl'))).sort();
const rows = new Map();
for (const engine of ENGINES) {
  for (const line of readFileSync(join(root, engine, 'agreement.jsonl'), 'utf8').split('\n')) {
    if (!line.trim()) continue;
    const r = JSON.parse(line);
    const row = rows.get(r.key) ?? { clean: {}, defect: [] };
    if (r.kind === 'clean') {
      const c = (row.clean[engine] ??= { mean: 0, outliers: 0, n: 0 });
      c.mean = Math.max(c.mean, r.mean);
      c.outliers = Math.max(c.outliers, r.outliers);
      c.n++;
    } else if (r.changeMax !== 0) row.defect.push({ engine, ...r }); // a defect that changes nothing is listed apart
    rows.set(r.key, row);
  }
}
if (asTs) {
  for (const [key, row] of [...rows].sort(([a], [b]) => a.localeCompare(b))) {
    const cells = Object.entries(row.clean)
      .sort(([a], [b]) => a.localeCompare(b))
      .map(([e, c]) => `${/^[a-z]+$/.test(e) ? e : `'${e}'`}: [${c.mean.toFixed(3)}, ${c.outliers}]`);
    console.log(`  '${key}': { ${cells.join(', ')} },`);
  }
  process.exit(0);
}
const pad = (s, n) => String(s).padEnd(n);
console.log(pad('key', 36), ...ENGINES.map((e) => pad(`${e} mean/outliers`, 22)), 'worst clean', ' | weakest defect (mean, outliers)');
for (const [key, row] of [...rows].sort(([a], [b]) => a.localeCompare(b))) {
  const cells = ENGINES.map((e) => (row.clean[e] ? `${row.clean[e].mean.toFixed(3)} / ${row.clean[e].outliers} (${row.clean[e].n})` : '-'));
  const worstMean = Math.max(0, ...Object.values(row.clean).map((c) => c.mean));
  const worstOutliers = Math.max(0, ...Object.values(row.clean).map((c) => c.outliers));
  const weakestMean = row.defect.length ? row.defect.reduce((a, b) => (b.mean < a.mean ? b : a)) : null;
  const weakestOutliers = row.defect.length ? row.defect.reduce((a, b) => (b.outliers < a.outliers ? b : a)) : null;
  console.log(
    pad(key, 36),
    ...cells.map((c) => pad(c, 22)),
    pad(`${worstMean.toFixed(3)} / ${worstOutliers}`, 12),
    weakestMean ? `| ${weakestMean.mean.toFixed(3)} (${weakestMean.label}, ${weakestMean.engine}); ${weakestOutliers.outliers} (${weakestOutliers.label}, ${weakestOutliers.engine})` : '',
  );
}
