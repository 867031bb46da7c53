/** Adds `#define NAME value` lines to a shader, after its `#version` line when it has one. */
export function withDefines(source: string, defines: Record<string, string | number | boolean>): string {
  const lines = Object.entries(defines)
    .filter(([, value]) => value !== false)
    .map(([name, value]) => (value === true ? `#define ${name}` : `#define ${name} ${value}`))
    .join('\n');
  if (!lines) return source;
  const versionLine = /^\s*#version[^\n]*\n/.exec(source);
  if (!versionLine) return `${lines}\n${source}`;
  return `${versionLine[0]}${lines}\n${source.slice(versionLine[0].length)}`;
}
