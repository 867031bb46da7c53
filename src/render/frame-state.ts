import type { mat4 } from 'gl-matrix';
import type { CameraMatrices } from '../scene/camera.js';
import type { VolumeSpace } from '../scene/volume-space.js';
import type { IntensityWindow } from '../volume/intensity-window.js';

/** Everything one frame depends on; the pipeline draws exactly this and keeps no other scene state. */
export interface FrameState {
  widthPx: number;
  heightPx: number;
  camera: CameraMatrices;
  /** Linear RGB 0..1 shown where nothing is. */
  background: [number, number, number];
  volume: VolumeFrameState | null;
  tracts: TractFrameState | null;
}

export interface VolumeFrameState {
  space: VolumeSpace;
  window: IntensityWindow;
  /** Of, Lf and s of the paper's equations. */
  opacity: number;
  light: number;
  steps: number;
}

export interface TractFrameState {
  minLengthMm: number;
  offsetMm: [number, number, number];
  /** Extra transform applied before the camera (identity for tracts already in world space). */
  transform?: mat4;
}
