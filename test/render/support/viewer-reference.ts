// The reference scene of what a viewer shows, read from its public properties (the data it loaded,
// the attributes it was given) and docs/api.md's defaults: for pictures of pages the tests do not
// build themselves (embedded bundles, framework examples, a phone), which are compared with the
// reference like every other picture.
import type { BrainVolumeViewer } from '../../../src/brain-volume-viewer.js';
import { defaultWindow, type ReferenceScene } from './reference-raycaster.js';
import type { Colormap } from './reference/meshes.js';

function numbers(text: string): number[] {
  return text.trim().split(/[\s,]+/).filter(Boolean).map(Number);
}

/** `#rgb` / `#rrggbb` as 0..1 channels. */
function colour(hex: string): [number, number, number] {
  const h = hex.replace('#', '');
  const full = h.length === 3 ? [...h].map((c) => c + c).join('') : h;
  return [0, 2, 4].map((i) => parseInt(full.slice(i, i + 2), 16) / 255) as [number, number, number];
}

/**
 * The reference of `viewer`'s volume, tracts, surfaces and network at `widthPx` × `heightPx` device
 * pixels. On WebGL1 the volume is sampled from the mosaic storage with the factors the viewer reports.
 */
export function referenceOfViewer(viewer: BrainVolumeViewer, widthPx: number, heightPx: number, extra: Partial<ReferenceScene> = {}): ReferenceScene {
  const volume = viewer.volume;
  const tracts = viewer.tractogram;
  const window = numbers(viewer.window);
  const offset = numbers(viewer.tractOffset);
  const range = numbers(viewer.overlayRange);
  const layout = viewer.activeRenderer === 'webgl1' ? viewer.mosaicLayout : null;
  return {
    widthPx,
    heightPx,
    pose: { azimuthDeg: viewer.azimuth, elevationDeg: viewer.elevation, zoom: viewer.zoom },
    background: colour(viewer.background),
    ...(volume
      ? {
          volume: {
            data: volume,
            window: window.length === 2 ? { min: Math.min(window[0]!, window[1]!), max: Math.max(window[0]!, window[1]!) } : defaultWindow(volume),
            opacity: viewer.opacity,
            light: viewer.light,
            steps: viewer.steps,
            ...(layout ? { mosaic: { factors: layout.downsample } } : {}),
          },
        }
      : {}),
    ...(tracts
      ? { tracts: { data: tracts, minLengthMm: viewer.minTractLength, offsetMm: (offset.length === 3 ? offset : [0, 0, 0]) as [number, number, number] } }
      : {}),
    ...(viewer.surfaceData.length
      ? {
          surfaces: {
            layers: viewer.surfaceData.map((data, i) => ({ data, overlay: viewer.overlayData[i] ?? null })),
            settings: {
              opacity: viewer.surfaceOpacity,
              overlayRange: range.length === 2 ? ([range[0]!, range[1]!] as [number, number]) : null,
              overlayThreshold: viewer.overlayThreshold,
              overlayColormap: referenceColormap(viewer.overlayColormap),
            },
          },
        }
      : {}),
    ...(viewer.networkData ? { network: { data: viewer.networkData, minWeight: viewer.networkMinWeight } } : {}),
    ...extra,
  };
}

/** The overlay maps the reference draws (docs/api.md states their stops); any other fails the test. */
function referenceColormap(name: string): Colormap {
  if (name === 'blue-white-red' || name === 'red-blue') return 'red-blue';
  if (name === 'grey' || name === 'hot') return name;
  throw new Error(`the reference draws the overlay maps grey, red-blue and hot, not "${name}"`);
}
