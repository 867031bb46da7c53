#include "../precision.glsl"
#define VARYING varying
#define TEXTURE2D texture2D
#define FRAG_COLOUR gl_FragColor
#include "../fibre-frag-main.glsl"
