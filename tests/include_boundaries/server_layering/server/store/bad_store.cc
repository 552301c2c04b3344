// Breaks rule 10: the store (a lower subsystem) includes the RPC layer above it.
#include "server/common/mutex.h"
#include "server/rpc/sizing_service.h"
