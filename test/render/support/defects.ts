// Injected defects: each is a deliberate mistake in the reference. Run on a scene, every defect must
// put the reference outside the scene's tolerance of the GPU picture, except where tolerance.ts
// lists it as uncaught and says why (no fibres to move, no volume to make denser, ...).
import { expect } from '@esm-bundle/chai';
import { difference, recordDefect, saveImage, withinTolerance } from './images.js';
import { referenceRender, type ReferenceDefects, type ReferenceScene } from './reference-raycaster.js';
import { DEFECTS, MEASURING, UNCAUGHT_DEFECTS, referenceTolerance, type DefectName } from './tolerance.js';

/** Half a voxel of the scene's volume, or of a 2 mm voxel when it has none. */
function halfVoxel(scene: ReferenceScene): [number, number, number] {
  const voxel = scene.volume?.data.voxelSize ?? [2, 2, 2];
  return [voxel[0]! / 2, voxel[1]! / 2, voxel[2]! / 2];
}

/** Whether the scene has the part a defect breaks (fibres to move, geometry to stop at, a volume to sample). */
function applies(name: DefectName, scene: ReferenceScene): boolean {
  if (name === 'fibres-half-voxel') return scene.tracts !== undefined;
  if (name === 'ray-ignores-fibres') return scene.volume !== undefined && (scene.tracts !== undefined || scene.surfaces !== undefined || scene.network !== undefined);
  return scene.volume !== undefined;
}

/** The reference's mistake that a defect names. */
export function defectFor(name: DefectName, scene: ReferenceScene): ReferenceDefects {
  switch (name) {
    case 'opacity-5%':
      return { opacityFactor: 1.05 };
    case 'fibres-half-voxel':
      return { fibreShiftMm: halfVoxel(scene) };
    case 'ray-ignores-fibres':
      return { ignoreGeometryDepth: true };
    case 'half-texel-shift':
      return { halfTexelShift: true };
    case 'reversed-slices':
      return { reversedSlices: true };
    case 'slice-off-by-one':
      return { sliceOffByOne: true };
    case 'tile-bleed':
      return { tileBleed: true };
  }
}

/**
 * Injects every defect (or those given) into `scene`'s reference (tile bleed only where a mosaic is
 * sampled) and
 * compares each defective reference with the GPU picture: outside the tolerance of `key` exactly
 * where tolerance.ts does not list the defect as uncaught for `key`.
 */
export async function expectDefectsCaught(
  gpu: Uint8ClampedArray,
  scene: ReferenceScene,
  clean: Uint8ClampedArray,
  key: string,
  label: string,
  defects: readonly DefectName[] = DEFECTS,
): Promise<void> {
  const wrong: string[] = [];
  const mosaic = scene.volume?.mosaic !== undefined;
  for (const defect of defects.filter((d) => d !== 'tile-bleed' || mosaic)) {
    // A defect of a part the scene does not have changes nothing: its picture is the clean one.
    const defective = applies(defect, scene) ? referenceRender({ ...scene, defects: defectFor(defect, scene) }) : clean;
    const change = difference(defective, clean);
    const d = difference(gpu, defective);
    const caught = !withinTolerance(d, referenceTolerance(key));
    const listed = UNCAUGHT_DEFECTS[defect]?.[key];
    recordDefect(key, `${label} with ${defect}`, d, change);
    console.log(
      `${label} ${defect}: changes the reference by mean ${change.meanAbs.toFixed(3)}, ${change.outliers} outliers, max ${change.maxAbs}; ` +
        `GPU vs defective mean ${d.meanAbs.toFixed(3)}, ${d.outliers} outliers: ${caught ? 'caught' : 'NOT caught'}`,
    );
    if (caught && change.maxAbs > 0) await saveImage(`${label}.defect-${defect}`.replace(/[^A-Za-z0-9._-]+/g, '_'), defective, scene.widthPx, scene.heightPx);
    if (caught && listed !== undefined) wrong.push(`${defect} is caught but listed as uncaught ("${listed}")`);
    if (!caught && listed === undefined) wrong.push(`${defect} is not caught: mean ${d.meanAbs.toFixed(3)}, ${d.outliers} outliers (change: mean ${change.meanAbs.toFixed(3)}, max ${change.maxAbs})`);
  }
  // Every defect is tried before the test fails, so one run shows all that slip through.
  if (!MEASURING) expect(wrong, `${label}: defects against tolerance.ts UNCAUGHT_DEFECTS for "${key}"`).to.deep.equal([]);
}
