// Page-wide switches that tests flip to force a code path a machine would not take by itself (a
// device without an extension, no parse worker, ...). Nothing in the library sets them; they are
// not part of the public API. One place, so a reader sees every such switch at once.

/**
 * Defects that show the skipping is read and tested: 'skip-everything' marks every brick empty;
 * 'leap-too-far' adds one brick to every empty brick's distance (a leap lands one brick past the
 * empty ones); 'box-too-small' cuts the occupied box by one brick on every side.
 */
export type EmptySpaceSkipping = 'on' | 'off' | 'skip-everything' | 'leap-too-far' | 'box-too-small';

export const testHooks = {
  /** Extensions treated as missing ("webgl2" makes WebGL2 contexts unavailable, "highp" mediump-only). */
  disabledExtensions: new Set<string>() as ReadonlySet<string>,
  /** False: always draw the full tracts (the simplified ones must look the same). */
  fibreSimplification: true,
  /** Empty-space skipping of the WebGL2 ray caster. */
  emptySpaceSkipping: 'on' as EmptySpaceSkipping,
  /** False: parse on the page's own thread, as when no worker can be started. */
  parseWorker: true,
  /**
   * Where the regions' selection runs: 'auto' on the GPU with a hardware WebGL2 context, else on the
   * CPU; 'gpu' on the GPU with any WebGL2 context (software too); 'cpu' always on the CPU.
   */
  gpuSelection: 'auto' as SelectionDevice,
  /** The clock the draft policy reads (ms): a test replaces it to control when an interaction counts as over. */
  now: () => performance.now(),
};

/** Makes the next contexts behave as if these extensions did not exist. */
export function setDisabledExtensionsForTesting(names: readonly string[]): void {
  testHooks.disabledExtensions = new Set(names);
}

/** Always draws the full tracts (false), or lets the level of detail choose (true). */
export function setFibreSimplificationForTesting(enabled: boolean): void {
  testHooks.fibreSimplification = enabled;
}

/** Turns empty-space skipping off (the pictures must not change), or breaks it on purpose. */
export function setEmptySpaceSkippingForTesting(mode: EmptySpaceSkipping): void {
  testHooks.emptySpaceSkipping = mode;
}

/** Parses on the page's own thread (false), as when no worker can be started. */
export function setParseWorkerForTesting(enabled: boolean): void {
  testHooks.parseWorker = enabled;
}

/** Replaces the clock of the draft policy (null: the real one), so a test decides when the user "stopped". */
export function setClockForTesting(now: (() => number) | null): void {
  testHooks.now = now ?? (() => performance.now());
}

export type SelectionDevice = 'auto' | 'gpu' | 'cpu';

/** Where the regions' selection runs (see testHooks.gpuSelection). */
export function setSelectionDeviceForTesting(device: SelectionDevice): void {
  testHooks.gpuSelection = device;
}
