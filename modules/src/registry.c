/* The static stage registry (FFmpeg-style list). */
#include "tubetree/modules.h"
