// Breaks rule 7: the server reaches into the client's commands (only
// client/credentials.h is open to it).
#include "client/credentials.h"
#include "client/commands.h"
