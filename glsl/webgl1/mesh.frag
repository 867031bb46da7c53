#include "../precision.glsl"
#define VARYING varying
#define TEXTURE2D texture2D
#define FRAG_COLOUR gl_FragColor
#include "../mesh-frag-main.glsl"
