// The element's numeric defaults and limits that its public API names (a leaf module: the published
// types of the element import it without reaching the render code).

/** The paper's original opacity factor Of. */
export const DEFAULT_OPACITY = 6;
/** The paper's 50 samples along the volume's longest edge. */
export const DEFAULT_STEPS = 50;
/** Most samples per longest edge on WebGL2 (the ray caster's loop bound is sized from it). */
export const WEBGL2_MAX_STEPS = 2048;
/** Most samples per longest edge on WebGL1, whose loops need a constant bound. */
export const WEBGL1_MAX_STEPS = 1024;
/** Most samples per longest edge a caller may ask for (`steps` above it is clamped): the WebGL2 bound. */
export const MAX_STEPS = WEBGL2_MAX_STEPS;
/** Translucent layers depth-peeled per frame: the front and back of both hemispheres. */
export const MAX_PEELED_LAYERS = 4;
