<script>
  // <brain-volume-viewer> in Svelte 5: attributes from state, events with on<name>.
  // (Svelte 4, or Svelte 5 outside runes mode: on:load={…} and on:error={…}.)

  // ?src=…&tracts=… load other files (the tests use small ones); the default is the demo's data.
  const params = new URLSearchParams(location.search);
  const src = params.get('src') ?? '../../../demo/data/mni_icbm152_t1_tal_nlin_sym_09a_converted.nii.gz';
  const tracts = params.get('tracts') ?? '../../../demo/data/synthetic_10k.trk';

  let opacity = $state(4);
  let status = $state('Loading…');
  let viewer;
  const loaded = new Set();

  // requestInit is a plain property with no attribute and no setter: Svelte would write it as an
  // attribute string, so assign it on the element itself.
  $effect(() => {
    viewer.requestInit = { credentials: 'same-origin' };
  });

  function onLoad(event) {
    loaded.add(event.detail.layer);
    status = `Loaded ${[...loaded].join(' and ')}.`;
    document.documentElement.dataset.loaded = [...loaded].sort().join(' ');
  }
  function onError(event) {
    status = `Error (${event.detail.code}): ${event.detail.message}`;
    document.documentElement.dataset.error = event.detail.code;
  }
</script>

<brain-volume-viewer
  bind:this={viewer}
  {src}
  {tracts}
  {opacity}
  aria-label="MNI152 T1 volume with synthetic tractography"
  onload={onLoad}
  onerror={onError}
></brain-volume-viewer>
<p>
  <label>Opacity <input id="opacity" bind:value={opacity} type="range" min="0" max="30" step="0.5" /> <output>{opacity}</output></label>
</p>
<p id="status" role="status">{status}</p>
