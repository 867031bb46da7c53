import * as twgl from 'twgl.js';
import resampleVert from '../../glsl/webgl1/overlay-resample.vert';
import resampleFrag from '../../glsl/webgl1/overlay-resample.frag';
import type { Volume } from '../loaders/types.js';
import { volumeFrame } from '../volume/intensity-window.js';
import { buildColourMosaic, buildLabelMosaic, buildValueMosaic, planMosaic, type MosaicLayout } from '../volume/mosaic.js';
import type { GpuResourceRegistry } from './gpu-resources.js';
import { LUT_WIDTH, OverlayResamplePass, OverlayUploadBase, type OverlayComposite } from './overlay-pass.js';

/** The uniforms of a mosaic's layout under the names `prefix`Texels, `prefix`Columns, `prefix`MosaicTexels. */
function layoutUniforms(prefix: string, layout: MosaicLayout): Record<string, unknown> {
  return {
    [`${prefix}Texels`]: [layout.tileWidth, layout.tileHeight, layout.slices],
    [`${prefix}Columns`]: layout.columns,
    [`${prefix}MosaicTexels`]: [layout.textureWidth, layout.textureHeight],
  };
}

/**
 * WebGL1: one overlay's frame of values in a 2D mosaic of its own grid (planMosaic, box-filtered when
 * it does not fit `maxSize`): scalars as 16 bits a voxel (LUMINANCE_ALPHA, interpolated in the shader), labels as their
 * value in RGB (NEAREST; never averaged, so a label volume too large for the mosaic is refused), colour
 * volumes as RGBA. The resample pass reads it at the overlay's own texture coordinates.
 */
export class OverlayMosaicSource extends OverlayUploadBase {
  private layout: MosaicLayout | null = null;
  private texelToValue: [number, number] = [1, 0];

  constructor(
    protected override readonly gl: WebGLRenderingContext,
    registry: GpuResourceRegistry,
    private readonly maxSize: number,
  ) {
    super(gl, registry);
  }

  uniforms(): Record<string, unknown> {
    const layout = this.layout!;
    return {
      u_values: this.values,
      u_lut: this.lut,
      u_lutTexels: [LUT_WIDTH, this.lutRows],
      u_lutSize: this.lutSize,
      u_labels: this.uploaded?.labels ?? false,
      u_rgb: this.uploaded?.colour ?? false,
      u_texelToValue: this.texelToValue,
      u_zeroBand: this.texelToValue[0] / 2,
      ...layoutUniforms('u_value', layout),
      u_valueScale: layout.scale,
    };
  }

  protected uploadValues(volume: Volume, frame: number, labels: boolean, colour: boolean): { texture: WebGLTexture; bytes: number } {
    const gl = this.gl;
    const shown = volumeFrame(volume, frame);
    let mosaic: { layout: MosaicLayout; texels: Uint8Array };
    let format: number = gl.RGBA;
    let filter: number = gl.LINEAR;
    if (colour) {
      mosaic = buildColourMosaic(shown, this.maxSize);
      this.texelToValue = [1, 0];
    } else if (labels) {
      mosaic = buildLabelMosaic(shown, this.maxSize);
      filter = gl.NEAREST;
      this.texelToValue = [1, 0];
    } else {
      const values = buildValueMosaic(shown, this.maxSize);
      mosaic = values;
      format = gl.LUMINANCE_ALPHA;
      // The resample shader interpolates the decoded values itself (exactly, on any device).
      filter = gl.NEAREST;
      this.texelToValue = [values.step, values.lo];
    }
    const { textureWidth: width, textureHeight: height } = mosaic.layout;
    gl.pixelStorei(gl.UNPACK_ALIGNMENT, 1);
    const texture = twgl.createTexture(gl, { width, height, internalFormat: format, format, type: gl.UNSIGNED_BYTE, src: mosaic.texels, auto: false, minMag: filter, wrap: gl.CLAMP_TO_EDGE });
    gl.pixelStorei(gl.UNPACK_ALIGNMENT, 4);
    this.layout = mosaic.layout;
    return { texture, bytes: mosaic.texels.length };
  }
}

/**
 * The colour grid as a mosaic: the grid asked for, made coarser until its tiles fit `maxSize` with no
 * downsampling left (the pass draws each tile; nothing is box-filtered).
 */
export function overlayMosaicLayout(dims: [number, number, number], maxSize: number): MosaicLayout {
  const fitted = planMosaic(dims, maxSize);
  return planMosaic([fitted.tileWidth, fitted.tileHeight, fitted.slices], maxSize);
}

/**
 * WebGL1: resamples the overlays into the composite mosaic: for each layer k of the grid, one
 * full-screen triangle per overlay into tile k's viewport.
 */
export class OverlayMosaicPass extends OverlayResamplePass<MosaicLayout> {
  constructor(gl: WebGLRenderingContext, registry: GpuResourceRegistry, colormaps: WebGLTexture, emptyTexture2d: WebGLTexture) {
    super(gl, registry, { vertex: resampleVert, fragment: resampleFrag }, colormaps, emptyTexture2d);
  }

  protected ensure(composite: OverlayComposite, layout: MosaicLayout): WebGLTexture {
    return composite.ensureMosaic(this.gl, layout.textureWidth, layout.textureHeight);
  }

  protected draw(texture: WebGLTexture, layout: MosaicLayout, perOverlay: Record<string, unknown>[]): void {
    const gl = this.gl;
    gl.framebufferTexture2D(gl.FRAMEBUFFER, gl.COLOR_ATTACHMENT0, gl.TEXTURE_2D, texture, 0);
    gl.viewport(0, 0, layout.textureWidth, layout.textureHeight);
    gl.clear(gl.COLOR_BUFFER_BIT);
    const { tileWidth: nx, tileHeight: ny, slices, columns } = layout;
    twgl.setUniforms(this.program, { u_baseTexels: [nx, ny, slices] });
    for (let k = 0; k < slices; k++) {
      const origin = [(k % columns) * nx, Math.floor(k / columns) * ny];
      gl.viewport(origin[0]!, origin[1]!, nx, ny);
      this.drawOverlays(perOverlay, { u_layer: k, u_tileOrigin: origin });
    }
    gl.framebufferTexture2D(gl.FRAMEBUFFER, gl.COLOR_ATTACHMENT0, gl.TEXTURE_2D, null, 0);
  }

  protected colourUniforms(texture: WebGLTexture, layout: MosaicLayout): Record<string, unknown> {
    return { u_overlayMosaic: texture, ...layoutUniforms('u_overlay', layout) };
  }
}
