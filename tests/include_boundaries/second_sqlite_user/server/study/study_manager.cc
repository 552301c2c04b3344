// A deliberate second SQLite user outside the store.
#include <sqlite3.h>
