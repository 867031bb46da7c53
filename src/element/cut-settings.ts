import {
  CutAttributeError,
  MAX_CLIP_PLANES,
  parseClipBox,
  parseClipLayers,
  parseClipPlanes,
  parseShownSlices,
  parseSlicePoint,
  type ClipLayer,
  type ClipPlane,
  type SceneCuts,
} from '../scene/scene-cuts.js';
import { finiteOr } from './attributes.js';

/** The element's attributes of slices, slab and clip planes, by property name. */
export const CUT_PROPERTIES = ['slices', 'showSlices', 'clipPlanes', 'clipBox', 'clipLayers'] as const;
export type CutProperty = (typeof CUT_PROPERTIES)[number];

/** Attribute names of CUT_PROPERTIES, for error events. */
export const CUT_ATTRIBUTES: Record<CutProperty, string> = {
  slices: 'slices',
  showSlices: 'show-slices',
  clipPlanes: 'clip-planes',
  clipBox: 'clip-box',
  clipLayers: 'clip-layers',
};

/** The numeric and boolean settings a frame's cuts read straight from the element. */
export interface CutView {
  sliceOpacity: number;
  crosshair: boolean;
  tractSlab: number;
}

/**
 * The last good value of each cut attribute: a refused value (wrong count, NaN, a zero normal, an
 * unknown name) throws a CutAttributeError and leaves the previous value in effect.
 */
export class CutSettings {
  /** null: the volume's centre. */
  point: [number, number, number] | null = null;
  shown: [boolean, boolean, boolean] = [false, false, false];
  private planes: ClipPlane[] = [];
  private box: ClipPlane[] = [];
  private layers: ReadonlySet<ClipLayer> = new Set<ClipLayer>(['volume']);

  /** Parses one attribute's new text; throws CutAttributeError when refused. */
  apply(property: CutProperty, text: string): void {
    switch (property) {
      case 'slices':
        this.point = parseSlicePoint(text);
        break;
      case 'showSlices':
        this.shown = parseShownSlices(text);
        break;
      case 'clipPlanes': {
        const planes = parseClipPlanes(text);
        this.checkCount(planes.length + this.box.length, 'clip-planes');
        this.planes = planes;
        break;
      }
      case 'clipBox': {
        const box = parseClipBox(text);
        this.checkCount(this.planes.length + box.length, 'clip-box');
        this.box = box;
        break;
      }
      case 'clipLayers':
        this.layers = parseClipLayers(text);
        break;
    }
  }

  private checkCount(count: number, attribute: string): void {
    if (count > MAX_CLIP_PLANES) {
      throw new CutAttributeError(`${attribute}: clip-planes and clip-box together make ${count} planes, more than the ${MAX_CLIP_PLANES} the viewer cuts with`);
    }
  }

  /** This frame's cuts, the crossing point defaulting to `centre` (RAS+ mm). */
  cuts(view: CutView, centre: readonly number[]): SceneCuts {
    const point = this.point ?? ([centre[0] ?? 0, centre[1] ?? 0, centre[2] ?? 0] as [number, number, number]);
    return {
      slices: {
        point,
        shown: this.shown,
        opacity: Math.min(1, Math.max(0, finiteOr(view.sliceOpacity, 1))),
        crosshair: view.crosshair,
      },
      tractSlabMm: Math.max(0, finiteOr(view.tractSlab, 0)),
      clipPlanes: [...this.planes, ...this.box],
      clipLayers: this.layers,
    };
  }
}
