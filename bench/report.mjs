// Turns the benchmark rows into the console table and bench/RESULTS.md.

const fmtMs = (ms) => (Number.isFinite(ms) ? ms.toFixed(0) : '—');
const fmtRatio = (r) => (Number.isFinite(r) ? `${r.toFixed(2)}×` : '—');
const fmtMb = (bytes) => (Number.isFinite(bytes) ? (bytes / 2 ** 20).toFixed(1) : '—');
const fmtPct = (f) => (Number.isFinite(f) ? `${(100 * f).toFixed(1)} %` : '—');
const fmtDb = (db) => (db === Infinity ? '∞ (identical)' : Number.isFinite(db) ? `${db.toFixed(1)} dB` : '—');

/** Ours/reference ratios of load and frame time, filled into each row (the reference row gets none). */
export function addRatios(rows) {
  for (const row of rows) {
    const ref = rows.find((r) => r.caseId === row.caseId && r.result?.ok && (row.compareWith ? r.engineId === row.compareWith : r.reference));
    if (!ref || row.reference || row.baselineFor || row.qualityReference || !row.result?.ok) continue;
    row.ratioBase = ref.engineLabel;
    row.loadRatio = row.result.loadToFirstFrameMs / ref.result.loadToFirstFrameMs;
    row.frameRatio = row.result.medianFrameMs / ref.result.medianFrameMs;
  }
}

/** Things a reader should know about this particular run, found by comparing the rows of a case. */
export function observations(rows) {
  const notes = [];
  for (const caseId of [...new Set(rows.map((r) => r.caseId))]) {
    const ok = rows.filter((r) => r.caseId === caseId && r.result?.ok);
    const counts = new Set(ok.map((r) => r.result.streamlines).filter((n) => n !== null));
    if (counts.size > 1) notes.push(`${caseId}: the engines loaded different numbers of streamlines (${[...counts].join(' vs ')}).`);
    const lit = ok.map((r) => r.litFraction).filter(Number.isFinite);
    if (lit.length > 1 && Math.max(...lit) > 1.25 * Math.min(...lit)) {
      notes.push(`${caseId}: covered screen area differs by more than 25 % (${lit.map(fmtPct).join(', ')}); frame times are less comparable.`);
    }
    for (const r of ok) {
      const lines = r.linesRow && ok.find((l) => l.engineId === r.linesRow);
      if (lines) {
        const cost = r.result.medianFrameMs / lines.result.medianFrameMs;
        notes.push(
          `${caseId} / ${r.engineId}: frame ${fmtMs(r.result.medianFrameMs)} ms = ${fmtRatio(cost)} ${r.costLabel ?? 'our lines'} (${r.linesRow}, ${fmtMs(lines.result.medianFrameMs)} ms); load ${fmtMs(r.result.loadToFirstFrameMs)} ms = ${fmtRatio(r.result.loadToFirstFrameMs / lines.result.loadToFirstFrameMs)} theirs.`,
        );
      }
      if (r.result.extraDraws !== 0 || r.result.idleDraws !== 0) {
        notes.push(`${caseId} / ${r.engineId}: ${r.result.extraDraws} extra draws during frames, ${r.result.idleDraws} while idle.`);
      }
    }
  }
  return notes;
}

function table(header, lines) {
  return [
    `| ${header.join(' | ')} |`,
    `|${header.map((h, i) => (i < 3 ? '---' : '---:')).join('|')}|`,
    ...lines.map((l) => `| ${l.join(' | ')} |`),
  ].join('\n');
}

export function mainTable(rows) {
  const header = ['case', 'engine', 'settings', 'load→first frame ms', 'median frame ms', 'ratio ours/NiiVue load', 'ratio frame', 'PSNR vs our reference'];
  return table(
    header,
    rows.map((r) => {
      const ok = r.result?.ok;
      return [
        r.caseLabel,
        r.engineLabel,
        r.settings,
        ok ? fmtMs(r.result.loadToFirstFrameMs) : `FAILED: ${r.result?.error ?? 'no result'}`,
        ok ? fmtMs(r.result.medianFrameMs) : '—',
        r.reference ? '1 (reference)' : r.baselineFor ? `1 (reference of ${r.baselineFor})` : r.qualityReference ? 'not compared' : ratioText(r, r.loadRatio),
        r.reference ? '1 (reference)' : r.baselineFor ? `1 (reference of ${r.baselineFor})` : r.qualityReference ? 'not compared' : ratioText(r, r.frameRatio),
        r.engineId === 'niivue' ? 'n/a (other transfer function)' : r.qualityReference ? 'the reference' : r.noPsnr ? `n/a (${typeof r.noPsnr === 'string' ? r.noPsnr : 'other opacity'})` : fmtDb(r.psnrDb),
      ];
    }),
  );
}

/** A ratio, naming its base when that is not the case's reference row. */
function ratioText(row, ratio) {
  return row.compareWith ? `${fmtRatio(ratio)} (vs ${row.compareWith})` : fmtRatio(ratio);
}

function passesText(row) {
  const passes = (row.passes ?? [row.result]).filter((p) => p?.ok);
  return `${passes.map((p) => fmtMs(p.loadToFirstFrameMs)).join(', ')} / ${passes.map((p) => fmtMs(p.medianFrameMs)).join(', ')}`;
}

export function detailTable(rows) {
  const header = [
    'case',
    'engine',
    'loaded ms (+ GPU work left, NiiVue)',
    'draws during load',
    'streamlines / points loaded',
    'per pass: load→first frame ms / median frame ms',
    'frame ms min / max (all passes)',
    'median `render` event ms',
    'draws per frame / idle draws',
    'median interactive draft ms (wall / `render` event)',
    'pickAt ms median / max',
    'longest main-thread task during load ms',
    'peak JS heap MB (load and frames)',
    'retained after GC: JS / ArrayBuffers MB',
    'our GPU MB',
    'lit pixels',
  ];
  return table(
    header,
    rows.map((r) => {
      const res = r.result;
      if (!res?.ok) return [r.caseLabel, r.engineLabel, ...header.slice(2).map(() => '—')];
      return [
        r.caseLabel,
        r.engineLabel,
        Number.isFinite(res.pendingGpuMs) ? `${fmtMs(res.loadedMs)} (+${fmtMs(res.pendingGpuMs)})` : fmtMs(res.loadedMs),
        String(res.drawsDuringLoad),
        res.streamlines === null ? '—' : `${res.streamlines} / ${res.points ?? '?'}`,
        passesText(r),
        `${fmtMs(Math.min(...res.frameWallMs))} / ${fmtMs(Math.max(...res.frameWallMs))}`,
        res.medianRenderEventMs === null ? 'n/a' : fmtMs(res.medianRenderEventMs),
        `${+(1 + res.extraDraws / (res.frameWallMs.length / (r.passes?.length ?? 1))).toFixed(2)} / ${res.idleDraws}`,
        Number.isFinite(res.medianDraftMs) ? `${fmtMs(res.medianDraftMs)} / ${fmtMs(res.medianDraftRenderEventMs)}` : 'n/a',
        Number.isFinite(res.medianPickMs) ? `${res.medianPickMs.toFixed(1)} / ${res.maxPickMs.toFixed(1)}` : 'n/a',
        fmtMs(res.longestLoadTaskMs),
        fmtMb(res.jsHeapBytes),
        `${fmtMb(r.retainedJsHeapBytes)} / ${fmtMb(r.retainedArrayBufferBytes)}`,
        res.gpuBytes === null ? 'n/a' : fmtMb(res.gpuBytes),
        fmtPct(r.litFraction),
      ];
    }),
  );
}

export function resultsMarkdown({ date, command, machine, browser, bundle, rows, totalSeconds, methodology, notes = [], sections = [] }) {
  return `<!-- generated by npm run bench (bench/run.mjs): do not edit, it is overwritten on every run -->
# Benchmark: brain-volume-viewer vs NiiVue

- date: ${date}
- command: \`${command}\` (total ${totalSeconds.toFixed(0)} s)
- machine: ${machine}
- browser: ${browser}
- engines: ${bundle}
- canvas: 800×600 CSS px, devicePixelRatio 1 (drawing buffers ${[...new Set(rows.filter((r) => r.result?.ok).map((r) => r.result.drawingBuffer.join('×')))].join(', ')})

${mainTable(rows)}

Ratios below 1 mean ours is faster. Headline frame time: wall time of one camera change until the
frame is finished on the GPU (see methodology).

### Details

Per-pass columns list every pass; the other columns are from the last pass.

${detailTable(rows)}

Screenshots of the last frame (written to the temp folder, not kept in the repository):
${rows
  .filter((r) => r.screenshot)
  .map((r) => `- ${r.caseId} / ${r.engineId}: \`${r.screenshot}\``)
  .join('\n')}
${notes.length ? `\n### Observations\n\n${notes.map((n) => `- ${n}`).join('\n')}\n` : ''}${sections.map((section) => `\n${section.trim()}\n`).join('')}
## Methodology

${methodology}
`;
}
