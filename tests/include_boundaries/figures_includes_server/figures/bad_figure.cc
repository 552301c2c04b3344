// A figure that reaches into the server: include_boundaries must reject it.
#include "server/store/store.h"
