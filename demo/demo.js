// The demo's slider panel: each input sets one attribute of the viewer.
const viewer = document.getElementById('viewer');
const status = document.getElementById('status');
const offset = [0, 0, 0];

function show(input) {
  const output = input.closest('label').querySelector('output');
  if (output) output.textContent = input.value;
}

for (const input of document.querySelectorAll('#controls input')) {
  show(input);
  input.addEventListener('input', () => {
    show(input);
    if (input.dataset.attr) viewer.setAttribute(input.dataset.attr, input.value);
    if (input.dataset.offset) {
      offset[Number(input.dataset.offset)] = Number(input.value);
      viewer.setAttribute('tract-offset', offset.join(' '));
    }
    if (input.dataset.hide) viewer.toggleAttribute(input.dataset.hide, !input.checked);
    if (input.dataset.flag) viewer.toggleAttribute(input.dataset.flag, input.checked);
    if (input.dataset.layer) setLayer(input.dataset.layer, input.checked);
    if (input.dataset.slice) {
      const shown = [...document.querySelectorAll('[data-slice]')].filter((box) => box.checked).map((box) => box.dataset.slice);
      viewer.setAttribute('show-slices', shown.join(' '));
    }
    if (input.dataset.clip !== undefined) viewer.setAttribute('clip-planes', input.checked ? input.dataset.clip : '');
    if (input.dataset.clipLayers) viewer.setAttribute('clip-layers', input.checked ? input.dataset.clipLayers : 'volume');
    if (input.dataset.region !== undefined) setRegion(input.checked);
    if (input.dataset.dim !== undefined) viewer.setAttribute('unselected', input.checked ? 'dim' : 'hide');
  });
}

// Virtual dissection: one include sphere (a <bvv-roi> child), its selection's count, and its download.
const exportButton = document.getElementById('export');
const selected = document.getElementById('selected');
function setRegion(on) {
  viewer.querySelector('bvv-roi')?.remove();
  if (on) {
    const roi = document.createElement('bvv-roi');
    Object.entries({ center: '-30 -20 20', radius: '8', mode: 'include', label: 'sphere' }).forEach(([name, value]) => roi.setAttribute(name, value));
    viewer.append(roi);
  }
  exportButton.disabled = !on;
  if (!on) selected.textContent = '';
}
viewer.addEventListener('selection', (event) => {
  const { selected: count, total } = event.detail;
  const roi = viewer.querySelector('bvv-roi');
  selected.textContent = roi ? `${count} of ${total} streamlines pass through the sphere at (${roi.center}) mm, radius ${roi.radius} mm.` : '';
});
exportButton.addEventListener('click', async () => {
  const blob = await viewer.exportTracts({ format: 'trx' });
  const link = Object.assign(document.createElement('a'), { href: URL.createObjectURL(blob), download: 'selection.trx' });
  link.click();
  setTimeout(() => URL.revokeObjectURL(link.href), 30_000);
});

// The picked-value readout: what a click (not a drag) points at.
const picked = document.getElementById('picked');
const mm = (p) => p.map((v) => v.toFixed(1)).join(', ');
viewer.addEventListener('pick', (event) => {
  const { layer, rasMm, voxel, value, streamline, plane } = event.detail;
  if (!layer) {
    picked.textContent = 'Background: nothing under the pointer.';
    return;
  }
  const what = layer === 'tracts' ? `streamline ${streamline}` : layer === 'slice' ? `the ${plane} slice` : layer;
  const inVolume = voxel ? ` · voxel [${voxel.join(', ')}] = ${value.toFixed(1)}` : '';
  picked.textContent = `${what} at (${mm(rasMm)}) mm${inVolume}`;
});

/** Optional layers: the attributes each one sets when switched on. */
const LAYERS = {
  surfaces: {
    surfaces: './data/lh.pial ./data/rh.pial',
    overlays: './data/lh.curv ./data/rh.curv',
  },
  network: { network: './data/synthetic_10k_dosenbach68.json' },
};

function setLayer(name, on) {
  for (const [attribute, value] of Object.entries(LAYERS[name])) {
    if (on) viewer.setAttribute(attribute, value);
    else viewer.removeAttribute(attribute);
  }
  // Removing the attribute keeps what was loaded: clear the data too.
  if (!on && name === 'surfaces') viewer.surfaceData = [];
  if (!on && name === 'network') viewer.networkData = null;
}

const loaded = new Set();
viewer.addEventListener('progress', (event) => {
  const { layer, loaded: bytes, total } = event.detail;
  status.textContent = `Loading ${layer}: ${(bytes / 1e6).toFixed(1)}${total ? ` of ${(total / 1e6).toFixed(1)}` : ''} MB`;
});
viewer.addEventListener('load', (event) => {
  loaded.add(event.detail.layer);
  status.textContent = `Loaded ${[...loaded].join(' and ')}.`;
});
viewer.addEventListener('error', (event) => {
  status.textContent = `Error (${event.detail.code}): ${event.detail.message}`;
});
viewer.addEventListener('render', (event) => {
  const { ms, renderer } = event.detail;
  status.textContent = `Loaded ${[...loaded].join(' and ') || 'nothing yet'} · last frame ${ms.toFixed(0)} ms (${renderer})`;
});
