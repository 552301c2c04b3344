// A deliberate wrong include: the engine must not see gRPC.
#include <grpcpp/grpcpp.h>
