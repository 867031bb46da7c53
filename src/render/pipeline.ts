import { SelectionPass } from './selection-pass.js';
import * as twgl from 'twgl.js';
import cubeVert2 from '../../glsl/cube.vert';
import cubeFrag2 from '../../glsl/cube.frag';
import raymarchVert2 from '../../glsl/raymarch.vert';
import raymarchFrag2 from '../../glsl/raymarch.frag';
import cubeVert1 from '../../glsl/webgl1/cube.vert';
import cubeFrag1 from '../../glsl/webgl1/cube.frag';
import raymarchVert1 from '../../glsl/webgl1/raymarch.vert';
import raymarchFrag1 from '../../glsl/webgl1/raymarch.frag';
import { MAX_PEELED_LAYERS, WEBGL1_MAX_STEPS, WEBGL2_MAX_STEPS } from '../limits.js';
import type { Volume } from '../loaders/types.js';
import { DEFAULT_MAX_MOSAIC_SIZE } from '../volume/mosaic.js';
import { COLORMAP_NAMES, COLORMAP_TEXELS, colormapTexels } from '../colour/colormaps.js';
import { MEDIUMP_MAX_MOSAIC_SIZE, instancing, type GL, type RendererKind, type Webgl1Capabilities, type Webgl2Capabilities } from './capabilities.js';
import { CubePass } from './cube-pass.js';
import type { FibreGeometry } from '../tracts/fibre-geometry.js';
import { FibreBuffers, FibrePass, type FibreDraw } from './fibre-pass.js';
import type { FrameState } from './frame-state.js';
import { GpuResourceRegistry } from './gpu-resources.js';
import { MeshBuffers, MeshPass, clearTargets, type MeshDraw, type PeelInputs } from './mesh-pass.js';
import type { MeshGeometry } from './mesh-geometry.js';
import { OverlayComposite, OverlayPass, OverlaySource, type OverlayColours, type OverlayUpload } from './overlay-pass.js';
import { OverlayMosaicPass, OverlayMosaicSource, overlayMosaicLayout } from './overlay-mosaic.js';
import { overlayGridDims } from '../volume/overlay-style.js';
import { RaymarchPass } from './raymarch-pass.js';
import { SlicePass } from './slice-pass.js';
import { cutUniforms } from '../scene/scene-cuts.js';
import { ColourDepthTargets, exitTarget, webgl1ExitTarget, type DepthStorage, type RenderTarget } from './render-targets.js';
import { MosaicSampler, Texture3dSampler, type VolumeSampler } from './volume-samplers.js';

/** Texture units the raymarch needs besides the layers: exit, geometry colour, geometry depth, volume, colour maps, overlay colours. */
const RAYMARCH_BASE_UNITS = 6;

/** One viewer's data on the GPU (in that viewer's registry), drawn by a shared pipeline. */
export interface ViewerResources {
  volume: VolumeSampler | null;
  /** Tract layers by key (matched to FrameState.tracts). */
  fibres: Map<string, FibreBuffers>;
  /** Surfaces and the network by key (matched to FrameState.meshes). */
  meshes: Map<string, MeshBuffers>;
  /** Overlay volumes by key (matched to FrameState.overlays). */
  overlays: Map<string, OverlayUpload>;
  /** The overlays resampled into a grid over the volume's cube. */
  composite: OverlayComposite | null;
}

/**
 * The paper's passes on one context, shared by every viewer that draws with it: the programs, the
 * unit cube and the intermediate targets live here once; each viewer brings its own volume and
 * fibres. Draws a viewer into the width x height corner of the canvas.
 */
export abstract class Pipeline {
  abstract readonly kind: RendererKind;
  /** Shared objects: programs, the cube, targets. */
  readonly registry: GpuResourceRegistry;
  protected abstract readonly cube: CubePass | null;
  protected abstract readonly fibres: FibrePass;
  protected abstract readonly raymarch: RaymarchPass;
  protected abstract readonly exit: RenderTarget | null;
  /** Fibres and opaque meshes: colour + depth (packed on WebGL1 without depth textures). */
  protected abstract readonly geometry: ColourDepthTargets;
  protected abstract readonly meshPass: MeshPass;
  protected abstract readonly slicePass: SlicePass;
  /** Colour + depth targets of the peeled translucent layers (empty where peeling is impossible). */
  protected layers: ColourDepthTargets[] = [];
  /** 1x1 transparent 2D texture: "depth 0" before the first peel, and a stand-in for unused 2D samplers. */
  protected emptyTexture2d!: WebGLTexture;
  /** The colour-map lookup texture every pass samples (src/colour/colormaps.ts). */
  protected colormaps!: WebGLTexture;

  /**
   * The context draws in software (SwiftShader, llvmpipe: no GPU). Work the CPU does as well there
   * (the regions' selection) is not given to it.
   */
  readonly softwareRenderer: boolean;

  constructor(protected readonly gl: GL) {
    this.registry = new GpuResourceRegistry(gl);
    this.softwareRenderer = isSoftwareRenderer(gl);
  }

  /** The 1x1 empty texture and the colour-map lookup texture, which the passes take in their constructors. */
  protected createSharedTextures(): void {
    const gl = this.gl;
    this.colormaps = this.registry.track(
      'texture',
      twgl.createTexture(gl, {
        width: COLORMAP_TEXELS,
        height: COLORMAP_NAMES.length,
        format: gl.RGBA,
        type: gl.UNSIGNED_BYTE,
        src: colormapTexels(),
        auto: false,
        minMag: gl.NEAREST,
        wrap: gl.CLAMP_TO_EDGE,
      }),
      COLORMAP_TEXELS * COLORMAP_NAMES.length * 4,
    );
    this.emptyTexture2d = this.registry.track(
      'texture',
      twgl.createTexture(gl, { width: 1, height: 1, format: gl.RGBA, type: gl.UNSIGNED_BYTE, src: new Uint8Array(4), auto: false, minMag: gl.NEAREST }),
      4,
    );
  }

  /** Creates `count` layer targets for depth peeling (colour + packed depth, see MeshPass and DepthStorage). */
  protected createLayers(count: number, storage: DepthStorage): void {
    for (let i = 0; i < count; i++) this.layers.push(ColourDepthTargets.create(this.gl, this.registry, storage));
  }

  /** What volume texture this device holds, with a viewer's `max-mosaic-size` (null: the device limit). */
  abstract volumeTextureLimit(maxMosaicSize: number | null): VolumeTextureLimit;

  /** Uploads a viewer's volume into `registry`; throws RangeError if the device cannot hold it. */
  abstract createVolume(volume: Volume, registry: GpuResourceRegistry, maxMosaicSize: number | null): VolumeSampler;

  /** An overlay volume's place on the GPU, in `registry` (its data is uploaded by its update). */
  abstract createOverlay(registry: GpuResourceRegistry): OverlayUpload;

  /** The overlays' colour over the volume's grid for this frame, or null (none shown). */
  protected abstract overlayColours(resources: ViewerResources, frame: FrameState): OverlayColours | null;

  /** The pass that evaluates the regions' selection on the GPU (WebGL2), made on first use; null on WebGL1. */
  selection(): SelectionPass | null {
    return null;
  }

  /** Uploads a viewer's tracts into `registry`. */
  createFibres(geometry: FibreGeometry, registry: GpuResourceRegistry): FibreBuffers {
    return new FibreBuffers(this.gl, registry, geometry, this.fibres.mode);
  }

  /** Uploads a viewer's mesh (a surface, the network) into `registry`. */
  createMesh(geometry: MeshGeometry, registry: GpuResourceRegistry): MeshBuffers {
    return new MeshBuffers(this.gl, registry, geometry);
  }

  /**
   * Draws one viewer's frame into the corner of the canvas: fibres and opaque meshes into colour +
   * depth, translucent meshes peeled into layers, the cube's exit points, then the raymarch.
   */
  draw(resources: ViewerResources, frame: FrameState): void {
    const { widthPx: w, heightPx: h, camera, pixelRatio } = frame;
    const gl = this.gl;
    const opaque: MeshDraw[] = [];
    const translucent: MeshDraw[] = [];
    for (const state of frame.meshes) {
      const buffers = resources.meshes.get(state.key);
      if (!buffers || state.opacity <= 0) continue;
      // Without peel targets a translucent mesh is drawn opaque rather than not at all.
      (state.opacity < 1 && this.layers.length > 0 ? translucent : opaque).push({ buffers, state });
    }
    const opaqueTracts: FibreDraw[] = [];
    const translucentTracts: FibreDraw[] = [];
    for (const state of frame.tracts) {
      const buffers = resources.fibres.get(state.key);
      if (!buffers) continue;
      (state.style.opacity < 1 && this.layers.length > 0 ? translucentTracts : opaqueTracts).push({ buffers, state });
    }
    const volume = resources.volume && frame.volume ? resources.volume : null;
    const sliced = resources.volume && frame.sliceSource ? resources.volume : null;
    const cuts = frame.cuts;
    // Slices need the volume they show; without peel targets translucent ones are drawn opaque.
    const showsSlices = sliced !== null && (cuts.slices.shown.some(Boolean) || cuts.slices.crosshair);
    const translucentSlices = showsSlices && cuts.slices.opacity < 1 && this.layers.length > 0;
    const slices = (peel: PeelInputs | null, targets: ColourDepthTargets) => {
      if (!showsSlices || (peel !== null) !== translucentSlices) return;
      this.slicePass.draw({ targets, widthPx: w, heightPx: h, worldToClip, volume: sliced!, volumeFrame: frame.sliceSource!, cuts, peel, overlays });
    };
    const overlays = this.overlayColours(resources, frame);
    const tractCuts = cutUniforms(cuts, 'tracts');
    const layerCount = translucent.length + translucentTracts.length > 0 || translucentSlices ? this.layers.length : 0;
    const layers = this.layers.slice(0, layerCount);
    for (const target of [this.exit, this.geometry, ...layers]) target?.ensureSize(w, h);
    const worldToClip = camera.worldToClip;
    const eye = camera.eye;
    clearTargets(gl, this.geometry, w, h);
    this.fibres.draw({ targets: this.geometry, widthPx: w, heightPx: h, pixelRatio, layers: opaqueTracts, camera, peel: null, cuts: tractCuts });
    this.meshPass.draw({ targets: this.geometry, widthPx: w, heightPx: h, meshes: opaque, worldToClip, eyeWorld: eye, peel: null, cuts });
    slices(null, this.geometry);
    // The crosshair of translucent slices is opaque.
    if (translucentSlices && cuts.slices.crosshair) {
      this.slicePass.draw({ targets: this.geometry, widthPx: w, heightPx: h, worldToClip, volume: sliced!, volumeFrame: frame.sliceSource!, cuts: { ...cuts, slices: { ...cuts.slices, shown: [false, false, false] } }, peel: null, overlays: null });
    }
    layers.forEach((layer, i) => {
      clearTargets(gl, layer, w, h);
      const peel: PeelInputs = {
        previousDepth: i === 0 ? null : layers[i - 1]!.depthTexture,
        opaqueDepth: this.geometry.depthTexture,
        opaquePacked: this.geometry.depthPacked,
        targetSize: this.geometry.size,
      };
      this.meshPass.draw({ targets: layer, widthPx: w, heightPx: h, meshes: translucent, worldToClip, eyeWorld: eye, peel, cuts });
      this.fibres.draw({ targets: layer, widthPx: w, heightPx: h, pixelRatio, layers: translucentTracts, camera, peel, cuts: tractCuts });
      slices(peel, layer);
    });
    if (this.cube && this.exit) this.cube.draw(this.exit, w, h, worldToClip, volume ? frame.volume!.space.textureToWorld : null);
    this.raymarch.draw(frame, volume, {
      targetSize: this.geometry.size,
      exit: this.exit,
      geometryColour: this.geometry.colourTexture,
      geometryDepth: this.geometry.depthTexture,
      packedDepth: this.geometry.depthPacked,
      layers: layers.map((t) => ({ colour: t.colourTexture, depth: t.depthTexture })),
      overlays: volume ? overlays : null,
    });
  }

  dispose(): void {
    this.registry.releaseAll();
  }
}

/** WebGL2: a 3D texture per volume (and its brick grid), float exit points, a depth texture, LINES with 32-bit indices. */
export class Webgl2Pipeline extends Pipeline {
  readonly kind = 'webgl2';
  protected readonly cube: CubePass;
  protected readonly fibres: FibrePass;
  protected readonly raymarch: RaymarchPass;
  protected readonly exit: RenderTarget;
  protected readonly geometry: ColourDepthTargets;
  protected readonly meshPass: MeshPass;
  protected readonly slicePass: SlicePass;
  readonly overlayPass: OverlayPass;

  constructor(
    protected override readonly gl: WebGL2RenderingContext,
    readonly capabilities: Webgl2Capabilities,
  ) {
    super(gl);
    try {
      this.createSharedTextures();
      this.cube = new CubePass(gl, this.registry, { vertex: cubeVert2, fragment: cubeFrag2 });
      // NOTE: LINES with 32-bit indices draw 715k points 20 % faster than LINE_STRIP with primitive
      // restart on SwiftShader (bench mni-t1-10k: 402 vs 504 ms a frame), for twice the index bytes.
      this.fibres = new FibrePass(gl, this.registry, {
        mode: 'lines32',
        colormaps: this.colormaps,
        emptyTexture2d: this.emptyTexture2d,
        instancing: instancing(gl),
        fragDepth: true,
      });
      this.meshPass = new MeshPass(gl, this.registry, true, this.colormaps, this.emptyTexture2d);
      const emptyVolume = this.emptyVolumeTexture();
      this.slicePass = new SlicePass(gl, this.registry, true, this.emptyTexture2d, this.colormaps, emptyVolume);
      this.overlayPass = new OverlayPass(gl, this.registry, this.colormaps, this.emptyTexture2d);
      this.raymarch = new RaymarchPass(gl, this.registry, {
        shaders: { vertex: raymarchVert2, fragment: raymarchFrag2 },
        maxSteps: WEBGL2_MAX_STEPS,
        maxLayers: MAX_PEELED_LAYERS,
        emptyTexture2d: this.emptyTexture2d,
        colormaps: this.colormaps,
        emptyVolumeUniforms: { u_volume: emptyVolume, u_bricks: emptyVolume, u_skipEmpty: false, u_overlayColours: emptyVolume },
      });
      this.exit = exitTarget(gl, this.registry, capabilities.exitFormat);
      this.geometry = ColourDepthTargets.create(gl, this.registry, 'textures');
      // One draw per peel: colour and packed depth as two render targets.
      this.createLayers(MAX_PEELED_LAYERS, 'packed-mrt');
    } catch (error) {
      this.registry.releaseAll();
      throw error;
    }
  }

  private selectionPass: SelectionPass | null = null;

  override selection(): SelectionPass {
    this.selectionPass ??= new SelectionPass(this.gl, this.registry);
    return this.selectionPass;
  }

  createOverlay(registry: GpuResourceRegistry): OverlayUpload {
    return new OverlaySource(this.gl, registry, this.capabilities.floatLinear, this.capabilities.max3dTextureSize);
  }

  protected overlayColours(resources: ViewerResources, frame: FrameState): OverlayColours | null {
    const base = resources.volume;
    if (!(base instanceof Texture3dSampler)) return noOverlays(resources);
    const dims = overlayGrid(base.dims, frame);
    if (!dims) return noOverlays(resources);
    return this.overlayPass.update(resources.composite!, resources.overlays, frame.overlays, dims, dims.join('x'), base.id);
  }

  volumeTextureLimit(): VolumeTextureLimit {
    return { kind: '3d', maxSide: this.capabilities.max3dTextureSize };
  }

  createVolume(volume: Volume, registry: GpuResourceRegistry): VolumeSampler {
    return new Texture3dSampler(this.gl, registry, volume, this.capabilities.floatLinear, this.capabilities.max3dTextureSize);
  }

  /** Bound to u_volume and u_bricks when a viewer has no volume: a sampler3D must never share a unit with a 2D texture. */
  private emptyVolumeTexture(): WebGLTexture {
    const gl = this.gl;
    const texture = twgl.createTexture(gl, {
      target: gl.TEXTURE_3D,
      width: 1,
      height: 1,
      depth: 1,
      internalFormat: gl.R8,
      format: gl.RED,
      type: gl.UNSIGNED_BYTE,
      src: new Uint8Array(1),
      auto: false,
      minMag: gl.NEAREST,
    });
    return this.registry.track('texture', texture, 1);
  }
}

/**
 * The same passes on WebGL1 (GLSL ES 1.00): the volume in a 2D mosaic with manual slice
 * interpolation, exit points in a float target when the device renders to float (else by the slab
 * test), the opaque geometry's depth in a depth texture or packed into RGBA8, 32-bit or chunked 16-bit indices.
 */
export class Webgl1Pipeline extends Pipeline {
  readonly kind = 'webgl1';
  protected readonly cube: CubePass | null;
  protected readonly fibres: FibrePass;
  protected readonly raymarch: RaymarchPass;
  protected readonly exit: RenderTarget | null;
  protected readonly geometry: ColourDepthTargets;
  protected readonly meshPass: MeshPass;
  protected readonly slicePass: SlicePass;
  /** Largest mosaic side the device allows (texture limit; 1024 without highp). */
  readonly deviceMaxMosaicSize: number;

  constructor(
    protected override readonly gl: WebGLRenderingContext,
    readonly capabilities: Webgl1Capabilities,
  ) {
    super(gl);
    this.deviceMaxMosaicSize = Math.min(capabilities.maxTextureSize, capabilities.highp ? Infinity : MEDIUMP_MAX_MOSAIC_SIZE);
    try {
      this.createSharedTextures();
      let exit: RenderTarget | null = null;
      if (capabilities.exitFormat) {
        try {
          exit = webgl1ExitTarget(gl, this.registry, capabilities.exitFormat);
        } catch {
          // NOTE: some drivers expose the float extensions but cannot render to them; fall back to the slab test.
          exit = null;
        }
      }
      this.exit = exit;
      this.cube = exit ? new CubePass(gl, this.registry, { vertex: cubeVert1, fragment: cubeFrag1 }) : null;
      const packed = !capabilities.depthTexture;
      this.fibres = new FibrePass(gl, this.registry, {
        mode: capabilities.uintIndices ? 'lines32' : 'lines16',
        colormaps: this.colormaps,
        emptyTexture2d: this.emptyTexture2d,
        instancing: capabilities.instancing ? instancing(gl) : null,
        fragDepth: capabilities.fragDepth,
      });
      this.geometry = ColourDepthTargets.create(gl, this.registry, packed ? 'packed' : 'textures');
      this.meshPass = new MeshPass(gl, this.registry, false, this.colormaps, this.emptyTexture2d);
      this.slicePass = new SlicePass(gl, this.registry, false, this.emptyTexture2d, this.colormaps);
      // Each peeled layer takes two of the fragment shader's texture units.
      const units = gl.getParameter(gl.MAX_TEXTURE_IMAGE_UNITS) as number;
      const layers = Math.max(0, Math.min(MAX_PEELED_LAYERS, Math.floor((units - RAYMARCH_BASE_UNITS) / 2)));
      this.createLayers(layers, 'packed');
      this.raymarch = new RaymarchPass(gl, this.registry, {
        shaders: { vertex: raymarchVert1, fragment: raymarchFrag1 },
        maxSteps: WEBGL1_MAX_STEPS,
        maxLayers: layers,
        emptyTexture2d: this.emptyTexture2d,
        colormaps: this.colormaps,
        defines: { BVV_FORCE_MEDIUMP: !capabilities.highp },
      });
    } catch (error) {
      this.registry.releaseAll();
      throw error;
    }
  }

  /** Made with the first overlay shown. */
  private overlayPass: OverlayMosaicPass | null = null;

  /** An overlay's values go into a mosaic as large as the device allows (max-mosaic-size bounds the base volume's alone). */
  createOverlay(registry: GpuResourceRegistry): OverlayUpload {
    return new OverlayMosaicSource(this.gl, registry, this.mosaicSize(null));
  }

  protected overlayColours(resources: ViewerResources, frame: FrameState): OverlayColours | null {
    const base = resources.volume;
    if (!(base instanceof MosaicSampler)) return noOverlays(resources);
    const dims = overlayGrid(base.layout.sourceDims, frame);
    if (!dims) return noOverlays(resources);
    const layout = overlayMosaicLayout(dims, this.mosaicSize(null));
    this.overlayPass ??= new OverlayMosaicPass(this.gl, this.registry, this.colormaps, this.emptyTexture2d);
    return this.overlayPass.update(resources.composite!, resources.overlays, frame.overlays, layout, `${layout.tileWidth}x${layout.tileHeight}x${layout.slices}`, base.id);
  }

  /** The mosaic is no larger than `max-mosaic-size`, the device limit, and 4096 by default. */
  volumeTextureLimit(maxMosaicSize: number | null): VolumeTextureLimit {
    return { kind: 'mosaic', maxSize: this.mosaicSize(maxMosaicSize) };
  }

  createVolume(volume: Volume, registry: GpuResourceRegistry, maxMosaicSize: number | null): VolumeSampler {
    return new MosaicSampler(this.gl, registry, volume, this.mosaicSize(maxMosaicSize));
  }

  private mosaicSize(maxMosaicSize: number | null): number {
    const requested = maxMosaicSize && maxMosaicSize > 0 ? maxMosaicSize : DEFAULT_MAX_MOSAIC_SIZE;
    return Math.min(this.deviceMaxMosaicSize, requested);
  }
}

/** No overlay shown: the colour grid goes (a shown one comes back drawn anew). */
function noOverlays(resources: ViewerResources): null {
  resources.composite?.dispose();
  return null;
}

/** The grid the overlays are resampled into over a base of `baseDims` (overlayGridDims), or null when none is shown or nothing shows the volume. */
function overlayGrid(baseDims: readonly number[], frame: FrameState): [number, number, number] | null {
  if (frame.overlays.length === 0 || !(frame.volume || frame.sliceSource)) return null;
  const m = (frame.volume ?? frame.sliceSource)!.space.textureToWorldLinear;
  const edgesMm = [0, 1, 2].map((a) => Math.hypot(m[3 * a]!, m[3 * a + 1]!, m[3 * a + 2]!));
  return overlayGridDims(baseDims, edgesMm, frame.overlays);
}

/**
 * The largest volume a pipeline holds: a 3D texture of at most `maxSide` voxels a side (WebGL2), or
 * a mosaic of at most `maxSize`² texels (WebGL1; larger volumes are box-filtered to fit, planMosaic).
 */
export type VolumeTextureLimit = { kind: '3d'; maxSide: number } | { kind: 'mosaic'; maxSize: number };

/** Renderer names of software rasterizers, as browsers report them. */
const SOFTWARE_RENDERERS = /swiftshader|llvmpipe|softpipe|software|basic render/i;

/** Whether the context's renderer (unmasked where the browser tells) is a software rasterizer. */
function isSoftwareRenderer(gl: GL): boolean {
  const renderer: unknown = gl.getParameter(gl.RENDERER);
  if (typeof renderer === 'string' && SOFTWARE_RENDERERS.test(renderer)) return true;
  // Chromium masks RENDERER; Firefox tells it there (and warns when the extension is asked for).
  const debug = gl.getExtension('WEBGL_debug_renderer_info');
  const unmasked: unknown = debug ? gl.getParameter(debug.UNMASKED_RENDERER_WEBGL) : null;
  return typeof unmasked === 'string' && SOFTWARE_RENDERERS.test(unmasked);
}
