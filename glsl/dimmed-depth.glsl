// The window depth of tracts the regions do not select, drawn with unselected="dim": almost the far
// end of the depth range (the camera's far plane lies just past the scene's box), so a dimmed tract
// never hides a selected one, a surface or the volume in front of it. Far enough from 1.0 for a
// 16-bit depth buffer to tell it from the cleared depth.
const float DIMMED_WINDOW_DEPTH = 0.9995;
