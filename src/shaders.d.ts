// Shader sources under glsl/ are imported as strings (scripts/glsl-plugin.mjs).
declare module '*.vert' {
  const source: string;
  export default source;
}
declare module '*.frag' {
  const source: string;
  export default source;
}
declare module '*.glsl' {
  const source: string;
  export default source;
}
