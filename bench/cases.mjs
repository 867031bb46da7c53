// What `npm run bench` measures: every case is run once per engine configuration, so adding a row of
// the table is adding an entry to one of these arrays (a 100k-tract case, a WebGL1 renderer, ...).
// Paths are relative to the shared data folder, served read-only under /shared-data/.

/**
 * @typedef {object} BenchCase
 * @property {string} id            short name, used for screenshot files and --only
 * @property {string} label         what the table shows
 * @property {string} volume        NIfTI path under the data folder
 * @property {string} [tracts]      TrackVis/TCK path under the data folder (NiiVue loads it as a mesh)
 * @property {string} [generatedTracts]  instead of `tracts`: a file bench/run.mjs generates into the temp folder
 * @property {number} [frames]      measured frames for this case (default: run.mjs's MEASURED_FRAMES)
 * @property {number} [runTimeoutMs]  longest one engine may take on this case (default: run.mjs's RUN_TIMEOUT_MS)
 * @property {number} longestDimVoxels  largest of the volume's dims; the "one sample per voxel" step count
 * @property {string[]} [engines]  only these engine ids run on this case (default: every engine whose `cases` allow it)
 */

/** @type {BenchCase[]} */
export const CASES = [
  {
    id: 'mni-t1',
    label: 'MNI152 T1 1 mm (197×233×189 uint8)',
    volume: 'volumes/mni_icbm152_t1_tal_nlin_sym_09a_converted.nii.gz',
    longestDimVoxels: 233,
  },
  {
    id: 'paper-t1-256',
    label: "paper's T1 256³ uint8",
    volume: 'paper/orig_T1_256.nii.gz',
    longestDimVoxels: 256,
  },
  {
    id: 'mni-t1-10k',
    label: 'MNI152 T1 + 10k tracts (715k points, .trk)',
    volume: 'volumes/mni_icbm152_t1_tal_nlin_sym_09a_converted.nii.gz',
    tracts: 'tracts/synthetic_10k.trk',
    longestDimVoxels: 233,
  },
  {
    // make_synthetic_tracts.py --n 100000 (its first 10 000 streamlines are synthetic_10k.trk).
    id: 'mni-t1-100k',
    label: 'MNI152 T1 + 100k tracts (7.16M points, .trk)',
    volume: 'volumes/mni_icbm152_t1_tal_nlin_sym_09a_converted.nii.gz',
    generatedTracts: 'synthetic_100k.trk',
    longestDimVoxels: 233,
    // Frames cost seconds here: the minimum of 5.
    frames: 5,
    // Tubes of 7.16M points take minutes to build (NiiVue) and tens of seconds a frame here.
    runTimeoutMs: 1_200_000,
  },
  {
    // make_synthetic_tracts.py --n 1000000 (issue 16; bench/prepare-scale.mjs makes it too): 823 MB,
    // 71.6M points. Our default GPU memory budget (1 GB) keeps 59 % of it. NiiVue, the paper's
    // setting, and the full-detail reference only: each load takes minutes (NiiVue's) and each frame
    // seconds.
    id: 'mni-t1-1m',
    label: 'MNI152 T1 + 1M tracts (71.6M points, .trk)',
    volume: 'volumes/mni_icbm152_t1_tal_nlin_sym_09a_converted.nii.gz',
    generatedTracts: 'synthetic_1m.trk',
    longestDimVoxels: 233,
    frames: 3,
    runTimeoutMs: 1_800_000,
    engines: ['niivue', 'ours-s50', 'ours-reference'],
  },
];

/**
 * @typedef {object} EngineConfig
 * @property {string} id           short name, used for screenshot files and --engines
 * @property {'niivue'|'ours'} engine  which page runs it (bench/niivue.html or bench/ours.html)
 * @property {boolean} [reference] the row the ratios of a case are taken against
 * @property {number|'longest'} [steps]  our `steps` ('longest' = the case's longestDimVoxels)
 * @property {number} [opacity]    our `opacity`
 * @property {string} [renderer]   our `renderer` attribute (auto / webgl2 / webgl1)
 * @property {number} [maxMosaicSize]  our `max-mosaic-size` (WebGL1)
 * @property {'auto'|'full'} [tractDetail]  our `tract-detail` (default auto: simplified tracts where pixels are large)
 * @property {string[]} [cases]    only these case ids (default: every case)
 * @property {boolean|string} [noPsnr]   another picture than the reference's: no PSNR (a string says why; default "other opacity")
 * @property {string} [compareWith]  the engine id the load and frame ratios of this row are taken against (default: the reference row)
 * @property {string} [baselineFor]  this row is the ratio base of other rows (named here), not compared itself
 * @property {string} [linesRow]  our lines row of the same settings: the frame-time cost of this row's tract shape is reported against it
 * @property {'lines'|'tubes'} [tractShape]  our `tract-shape`
 * @property {number} [tractRadius]  our `tract-radius`, mm
 * @property {number} [tractOpacity]  our `tract-opacity`
 * @property {number} [fiberRadius]  NiiVue's mesh `fiberRadius` (its own tubes: a CPU tube mesh, `fiberSides` 5), mm
 * @property {boolean} [qualityReference]  not a timing row: the high-step picture PSNR is measured against
 * @property {string} [psnrAgainst]  the quality reference row this row's PSNR is taken against (default ours-reference)
 */

/** @type {EngineConfig[]} */
export const ENGINES = [
  { id: 'niivue', engine: 'niivue', reference: true },
  // The paper's settings: what the element does out of the box.
  { id: 'ours-s50', engine: 'ours', steps: 50, opacity: 6, renderer: 'auto' },
  // About one sample per voxel along the longest edge, which is what NiiVue's ray caster takes:
  // the row to compare when equal image quality matters.
  { id: 'ours-s1vox', engine: 'ours', steps: 'longest', opacity: 6, renderer: 'auto' },
  // What limits the row above: the paper's equations at opacity 6 let a ray go ~100 samples into
  // tissue before A reaches 1. At 10x the opacity rays stop near the surface, as NiiVue's default
  // (opaque-looking) rendering does: same sampling density, a different picture (so no PSNR).
  { id: 'ours-s1vox-o60', engine: 'ours', steps: 'longest', opacity: 60, renderer: 'auto', cases: ['mni-t1', 'paper-t1-256'], noPsnr: true },
  // Opacity 1: the translucent look that shows fibres inside the anatomy. A ray seldom reaches A = 1
  // and crosses the whole head: the frame is all samples. Its PSNR is taken against a reference at
  // the same opacity.
  { id: 'ours-s1vox-o1', engine: 'ours', steps: 'longest', opacity: 1, renderer: 'auto', cases: ['mni-t1', 'paper-t1-256'], psnrAgainst: 'ours-reference-o1' },
  // The paper's WebGL1 path: the volume in a 2D mosaic, whole (4096) and at the paper's mobile size (1024).
  { id: 'ours-webgl1-4096', engine: 'ours', steps: 50, opacity: 6, renderer: 'webgl1', maxMosaicSize: 4096, cases: ['mni-t1', 'mni-t1-10k'] },
  { id: 'ours-webgl1-1024', engine: 'ours', steps: 50, opacity: 6, renderer: 'webgl1', maxMosaicSize: 1024, cases: ['mni-t1', 'mni-t1-10k'] },
  // Tract shapes (issue 12) on the tract cases: NiiVue's tubes (fiberRadius, a CPU-built mesh), our
  // impostor tubes of the same radius, and our lines as one translucent layer (opacity 0.5, depth-peeled).
  { id: 'niivue-tubes', engine: 'niivue', fiberRadius: 0.5, cases: ['mni-t1-10k', 'mni-t1-100k'], baselineFor: 'ours-tubes', noPsnr: 'NiiVue' },
  {
    id: 'ours-tubes',
    engine: 'ours',
    steps: 50,
    opacity: 6,
    renderer: 'auto',
    tractShape: 'tubes',
    tractRadius: 0.5,
    cases: ['mni-t1-10k', 'mni-t1-100k'],
    compareWith: 'niivue-tubes',
    linesRow: 'ours-s50',
    noPsnr: 'tubes, not lines',
  },
  {
    id: 'ours-translucent',
    engine: 'ours',
    steps: 50,
    opacity: 6,
    renderer: 'auto',
    tractOpacity: 0.5,
    cases: ['mni-t1-10k', 'mni-t1-100k'],
    linesRow: 'ours-s50',
    noPsnr: 'translucent tracts',
  },
  // Slices and clipping (issue 13): three opaque slices through the centre, and a clip plane cutting
  // away the right half of the volume, each against the same frame without them (aims: at most 1.1x,
  // and no slower).
  {
    id: 'ours-slices',
    engine: 'ours',
    steps: 50,
    opacity: 6,
    renderer: 'auto',
    showSlices: 'axial coronal sagittal',
    cases: ['mni-t1', 'mni-t1-10k'],
    linesRow: 'ours-s50',
    costLabel: 'no slices',
    noPsnr: 'slices shown',
  },
  {
    id: 'ours-clipped',
    engine: 'ours',
    steps: 50,
    opacity: 6,
    renderer: 'auto',
    clipPlanes: '1 0 0 0',
    cases: ['mni-t1', 'mni-t1-10k'],
    linesRow: 'ours-s50',
    costLabel: 'unclipped',
    noPsnr: 'half the volume cut away',
  },
  // Overlay volumes (issue 15): the MNI brain mask in its own 2 mm grid through `cool` (its 1s magenta, half opaque), then also the
  // z-map fixture (test/fixtures/colour) through hot and cool; each against the frame without them
  // (aims: at most 1.3x and 1.6x).
  {
    id: 'ours-overlay-1',
    engine: 'ours',
    steps: 50,
    opacity: 6,
    renderer: 'auto',
    overlays: [{ src: '/shared-data/volumes/mni152_brain_mask_2mm.nii.gz', colormap: 'cool', threshold: '0.5', opacity: '0.5' }],
    cases: ['mni-t1', 'mni-t1-10k'],
    linesRow: 'ours-s50',
    costLabel: 'no overlay',
    noPsnr: 'an overlay shown',
  },
  {
    id: 'ours-overlay-2',
    engine: 'ours',
    steps: 50,
    opacity: 6,
    renderer: 'auto',
    overlays: [
      { src: '/shared-data/volumes/mni152_brain_mask_2mm.nii.gz', colormap: 'cool', threshold: '0.5', opacity: '0.5' },
      { src: '/test/fixtures/colour/zstat_float32.nii.gz', colormap: 'hot', 'negative-colormap': 'cool', threshold: '2', range: '2 8' },
    ],
    cases: ['mni-t1', 'mni-t1-10k'],
    linesRow: 'ours-s50',
    costLabel: 'no overlay',
    noPsnr: 'two overlays shown',
  },
  // The same two overlays on the WebGL1 path (mosaics), against its frame without them.
  {
    id: 'ours-webgl1-overlay-2',
    engine: 'ours',
    steps: 50,
    opacity: 6,
    renderer: 'webgl1',
    maxMosaicSize: 4096,
    overlays: [
      { src: '/shared-data/volumes/mni152_brain_mask_2mm.nii.gz', colormap: 'cool', threshold: '0.5', opacity: '0.5' },
      { src: '/test/fixtures/colour/zstat_float32.nii.gz', colormap: 'hot', 'negative-colormap': 'cool', threshold: '2', range: '2 8' },
    ],
    cases: ['mni-t1'],
    linesRow: 'ours-webgl1-4096',
    costLabel: 'no overlay (WebGL1)',
    noPsnr: 'two overlays shown',
  },
  // Four samples per voxel: the picture the other rows' PSNR is taken against (its time is not compared).
  { id: 'ours-reference', engine: 'ours', steps: 'reference', opacity: 6, renderer: 'webgl2', tractDetail: 'full', qualityReference: true },
  { id: 'ours-reference-o1', engine: 'ours', steps: 'reference', opacity: 1, renderer: 'webgl2', tractDetail: 'full', qualityReference: true, cases: ['mni-t1', 'paper-t1-256'] },
];

/** Samples per voxel (along the longest edge) of the quality reference. */
export const REFERENCE_SAMPLES_PER_VOXEL = 4;
