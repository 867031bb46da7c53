<script setup>
// <brain-volume-viewer> in Vue 3: the compiler is told it is a custom element
// (compilerOptions.isCustomElement, in scripts/build-examples.mjs or vite.config.js).
import { ref } from 'vue';

// ?src=…&tracts=… load other files (the tests use small ones); the default is the demo's data.
const params = new URLSearchParams(location.search);
const src = params.get('src') ?? '../../../demo/data/mni_icbm152_t1_tal_nlin_sym_09a_converted.nii.gz';
const tracts = params.get('tracts') ?? '../../../demo/data/synthetic_10k.trk';

const opacity = ref(4);
const status = ref('Loading…');
// An object for a property that has no attribute: bound with .prop, Vue assigns it instead of writing an attribute.
const requestInit = { credentials: 'same-origin' };
const loaded = new Set();

function onLoad(event) {
  loaded.add(event.detail.layer);
  status.value = `Loaded ${[...loaded].join(' and ')}.`;
  document.documentElement.dataset.loaded = [...loaded].sort().join(' ');
}
function onError(event) {
  status.value = `Error (${event.detail.code}): ${event.detail.message}`;
  document.documentElement.dataset.error = event.detail.code;
}
</script>

<template>
  <brain-volume-viewer
    :src="src"
    :tracts="tracts"
    :opacity="opacity"
    :requestInit.prop="requestInit"
    aria-label="MNI152 T1 volume with synthetic tractography"
    @load="onLoad"
    @error="onError"
  ></brain-volume-viewer>
  <p>
    <label>Opacity <input id="opacity" v-model.number="opacity" type="range" min="0" max="30" step="0.5" /> <output>{{ opacity }}</output></label>
  </p>
  <p id="status" role="status">{{ status }}</p>
</template>
