import { createApp } from 'vue';
// Defines the element (once, however often it is imported).
import 'brain-volume-viewer';
import App from './App.vue';

createApp(App).mount('#app');
