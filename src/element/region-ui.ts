// The controls panel's region list (src/element/controls-panel.ts): a row per `<bvv-roi>` child (its
// mode, a sphere's radius, remove), "Add sphere" at the slices' crossing point (else the scene's
// centre) and "Export selection", which downloads the selected streamlines of the first tract layer.
import { ROI_TAG, type BvvRoi } from '../layers/bvv-roi.js';
import type { RegionMode } from '../tracts/selection.js';

export type ExportFormat = 'trx' | 'tck' | 'trk';
export const EXPORT_FORMATS: readonly ExportFormat[] = ['trx', 'tck', 'trk'];
export const REGION_MODES: readonly RegionMode[] = ['include', 'exclude', 'endpoint'];

/** What the panel shows and moves of one region. */
export interface RegionRow {
  label: string;
  /** `sphere`, `box`, or `labels` (a label volume). */
  shape: 'sphere' | 'box' | 'labels';
  mode: string;
  radius: number;
  set(change: { mode?: string; radius?: number }): void;
  remove(): void;
}

/** The panel's region list and the selection's totals over the tract layers. */
export interface RegionControls {
  rows: RegionRow[];
  selected: number;
  total: number;
  addSphere(): void;
  exportSelection(format: ExportFormat): void;
}

/** What the region list needs of the viewer. */
export interface RegionControlsHost extends HTMLElement {
  /** The slices' crossing point (RAS+ mm), else the scene's centre. */
  regionPlacementPoint(): [number, number, number];
  exportTracts(options: { format: ExportFormat; selection?: boolean }): Promise<Blob>;
  /** The include regions' labels joined by "+" (the exported file's name), else "selection". */
  readonly selectionFileName: string;
}

/** A sphere a new region gets, mm. */
export const NEW_SPHERE_RADIUS_MM = 8;

export function regionControls(viewer: RegionControlsHost, counts: { selected: number; total: number }): RegionControls {
  const children = [...viewer.children].filter((child): child is BvvRoi => child.localName === ROI_TAG);
  return {
    rows: children.map((roi, i) => ({
      label: roi.label.trim() || `Region ${i + 1}`,
      shape: roi.src ? 'labels' : roi.shape === 'box' ? 'box' : 'sphere',
      mode: roi.mode,
      radius: roi.radius,
      set(change) {
        if (change.mode !== undefined) roi.mode = change.mode;
        if (change.radius !== undefined) roi.radius = change.radius;
      },
      remove: () => roi.remove(),
    })),
    ...counts,
    addSphere() {
      const roi = document.createElement(ROI_TAG);
      roi.center = viewer.regionPlacementPoint().map((v) => Number(v.toFixed(1))).join(' ');
      roi.radius = NEW_SPHERE_RADIUS_MM;
      roi.label = `Region ${children.length + 1}`;
      viewer.append(roi);
    },
    exportSelection(format) {
      void viewer.exportTracts({ format }).then((blob) => download(blob, `${viewer.selectionFileName}.${format}`));
    },
  };
}

/** Saves a blob as a file through a temporary link. */
function download(blob: Blob, name: string): void {
  const url = URL.createObjectURL(blob);
  const link = document.createElement('a');
  link.href = url;
  link.download = name;
  link.click();
  // Firefox starts the download after click() returns: the URL lives a while longer.
  setTimeout(() => URL.revokeObjectURL(url), 30_000);
}
