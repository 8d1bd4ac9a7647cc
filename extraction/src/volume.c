/* tt_volume helpers. */
#include "tubetree/extraction.h"
