// highp where the fragment shader has it; BVV_FORCE_MEDIUMP tests the mediump path on any device.
#if defined(GL_FRAGMENT_PRECISION_HIGH) && !defined(BVV_FORCE_MEDIUMP)
precision highp float;
#else
precision mediump float;
#endif
