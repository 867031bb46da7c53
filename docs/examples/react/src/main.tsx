// <brain-volume-viewer> in React: an attribute bound to state (opacity), events through a ref.
import { StrictMode, useLayoutEffect, useRef, useState } from 'react';
import { createRoot } from 'react-dom/client';
// Defines the element (once, however often it is imported).
import 'brain-volume-viewer';
import type { BrainVolumeViewer, ErrorEventDetail, LoadEventDetail } from 'brain-volume-viewer';
// JSX typing of the tag: attribute names and types, `ref` as the element.
import type {} from 'brain-volume-viewer/types/react';

// ?src=…&tracts=… load other files (the tests use small ones); the default is the demo's data.
const params = new URLSearchParams(location.search);
const SRC = params.get('src') ?? '../../../demo/data/mni_icbm152_t1_tal_nlin_sym_09a_converted.nii.gz';
const TRACTS = params.get('tracts') ?? '../../../demo/data/synthetic_10k.trk';

function App() {
  const [opacity, setOpacity] = useState(4);
  const [status, setStatus] = useState('Loading…');
  const viewer = useRef<BrainVolumeViewer>(null);

  // Events and properties without an attribute go through the ref: this works in React 18 and 19.
  // (React's own onLoad / onError props are for <img> and friends; they do not reach this element.)
  // A layout effect runs in the same task as the element's creation, before any load can finish.
  useLayoutEffect(() => {
    const element = viewer.current;
    if (!element) return undefined;
    const loaded = new Set<string>();
    const onLoad = (event: CustomEvent<LoadEventDetail>) => {
      loaded.add(event.detail.layer);
      setStatus(`Loaded ${[...loaded].join(' and ')}.`);
      document.documentElement.dataset.loaded = [...loaded].sort().join(' ');
    };
    const onError = (event: CustomEvent<ErrorEventDetail>) => {
      setStatus(`Error (${event.detail.code}): ${event.detail.message}`);
      document.documentElement.dataset.error = event.detail.code;
    };
    const listening = new AbortController();
    element.addEventListener('load', onLoad, { signal: listening.signal });
    element.addEventListener('error', onError, { signal: listening.signal });
    // An object property: React 18 would turn it into the string "[object Object]" as an attribute.
    element.requestInit = { credentials: 'same-origin' };
    return () => listening.abort();
  }, []);

  return (
    <>
      <brain-volume-viewer
        ref={viewer}
        src={SRC}
        tracts={TRACTS}
        opacity={opacity}
        aria-label="MNI152 T1 volume with synthetic tractography"
      ></brain-volume-viewer>
      <p>
        <label>
          Opacity{' '}
          <input id="opacity" type="range" min={0} max={30} step={0.5} value={opacity} onChange={(e) => setOpacity(Number(e.target.value))} />{' '}
          <output>{opacity}</output>
        </label>
      </p>
      <p id="status" role="status">
        {status}
      </p>
    </>
  );
}

createRoot(document.getElementById('root')!).render(
  <StrictMode>
    <App />
  </StrictMode>,
);
