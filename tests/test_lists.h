/* Every floor keeps its own list; the runner includes them all. */
#include "list_mesher.h"
#ifndef TT_MESHER_ONLY
#include "list_extraction.h"
#include "list_modules.h"
#include "list_apps.h"
#endif
