// A deliberate wrong include: the client must not see server code.
#include "server/store/store.h"
