// Breaks rule 10: a server source outside every subsystem folder.
#include "server/common/clock.h"
