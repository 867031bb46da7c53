import { mount } from 'svelte';
// Defines the element (once, however often it is imported). Importing it before mount() matters:
// Svelte assigns properties only to an element that is already defined.
import 'brain-volume-viewer';
import App from './App.svelte';

mount(App, { target: document.getElementById('app') });
