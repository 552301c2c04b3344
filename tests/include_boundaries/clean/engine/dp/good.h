// Pure C++ only.
#include <vector>
#include "engine/common/status.h"
