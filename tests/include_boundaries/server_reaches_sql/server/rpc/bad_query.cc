// Breaks rule 10: the RPC layer reaches into the store's SQL layer, the
// store's internals, instead of going through server/store/store.h.
#include "server/store/store.h"
#include "server/store/sql/statement.h"
