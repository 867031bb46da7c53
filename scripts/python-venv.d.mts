// Types of scripts/python-venv.mjs (for the TypeScript tests that import it).

/** What to tell a person who has no usable Python. */
export const PYTHON_INSTALL_HINT: string;

/** A ready venv, or why there is none. */
export type PythonEnv =
  | { python: string; dir: string; created: boolean }
  | { python: null; reason: string; install: string };

/** A venv with the packages of `requirementsFile` (relative to the repository root) installed, made once and reused. */
export function ensurePythonEnv(requirementsFile: string, options?: { log?: (message: string) => void }): PythonEnv;
