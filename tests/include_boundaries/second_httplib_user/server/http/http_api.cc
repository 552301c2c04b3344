// A deliberate second cpp-httplib user outside the dashboard binding.
#include <httplib.h>
