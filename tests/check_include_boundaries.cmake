# The library graph of hevsize, enforced on the sources (ROOT_DIR).
#
#   engine/ (hevsize_engine, engine/report)   pure C++: Eigen, NLopt
#     ^
#   api/ (hevsize_api)                        + protobuf (hevsize_proto)
#     ^
#   figures/ (hevsize_figures)                SVG of proto messages + engine model
#     ^                 ^
#   server/             client/, tools/       + gRPC; server + SQLite
#
# Rules (a violation fails with the file, the include and the rule):
#  1. engine/ includes no gRPC, protobuf, generated .pb.h or SQLite header,
#     and nothing from api/, server/, client/ or tools/;
#  2. api/ includes nothing from server/, client/ or tools/, and no SQLite or
#     gRPC header (it is the schema seam, not a transport);
#  3. server/ and client/ include nothing from tools/hevsize_engine/ (the offline tool);
#     tools/cli/ (shared CLI11 validators) is open to the command lines;
#  4. client/ and tools/ include nothing from server/, and client/ links no
#     server library (hevsize_server*, hevsize_store) in client/CMakeLists.txt;
#  5. exactly one file includes nlopt.hpp (engine/design/nlopt_driver.cc);
#  6. only the store's SQL layer includes sqlite3.h (SQLITE_ALLOWED below);
#  7. figures/ includes nothing from server/, client/ or tools/, no SQLite
#     and no gRPC header (it draws messages; the server and the client both
#     use it), and engine/ and api/ include nothing from figures/;
#  8. only the dashboard's HTTP binding (server/http/http_server.cc) includes
#     cpp-httplib's httplib.h (HTTPLIB_ALLOWED below).
#  9. server/ includes from client/ only the channel credentials
#     (client/credentials.h, library hevsize_client_channel: the coordinator
#     dials its evaluators as the client dials a server; docs/design/scale-out.md),
#     never the client's commands, rendering or watch.
# 10. server/ is one folder per subsystem library (server/CMakeLists.txt), and
#     a subsystem includes only from itself and from those below it:
#       common        -
#       store         common
#       observability common
#       security      common
#       evaluation    common store observability
#       study         common store observability evaluation
#       rpc           common store observability security evaluation study
#       http          common store observability security evaluation study rpc
#       app           every subsystem
#     No source lives directly in server/, and the store's SQL layer
#     (server/store/sql/) is the store's internals: only server/store/
#     includes it.
# tests/ is exempt: tests may reach into any layer.
cmake_policy(SET CMP0007 NEW)
if(NOT ROOT_DIR)
  message(FATAL_ERROR "check_include_boundaries: pass -DROOT_DIR=<source tree>")
endif()

set(NLOPT_ALLOWED "engine/design/nlopt_driver.cc")
# The SQL layer's two .cc files; their headers only forward-declare the handles.
set(SQLITE_ALLOWED_REGEX "^server/store/sql/(connection|statement)\\.cc$")

# The dashboard's one cpp-httplib user; the API, the event feed and the
# figures know no HTTP library.
set(HTTPLIB_ALLOWED "server/http/http_server.cc")

# Rule 10: each subsystem and the subsystems it may include from.
set(SERVER_LAYERS
  "common:"
  "store:common"
  "observability:common"
  "security:common"
  "evaluation:common,store,observability"
  "study:common,store,observability,evaluation"
  "rpc:common,store,observability,security,evaluation,study"
  "http:common,store,observability,security,evaluation,study,rpc"
  "app:common,store,observability,security,evaluation,study,rpc,http")
set(server_subsystems "")
foreach(entry ${SERVER_LAYERS})
  string(REPLACE ":" ";" parts "${entry}")
  list(GET parts 0 name)
  list(APPEND server_subsystems ${name})
  list(LENGTH parts np)
  set(allowed_${name} ${name})
  if(np GREATER 1)
    list(GET parts 1 below)
    string(REPLACE "," ";" below "${below}")
    list(APPEND allowed_${name} ${below})
  endif()
endforeach()

set(violations "")
macro(violate file line rule)
  list(APPEND violations "${file}: '${line}' breaks rule: ${rule}")
endmacro()

file(GLOB_RECURSE sources RELATIVE ${ROOT_DIR}
     ${ROOT_DIR}/engine/*.h ${ROOT_DIR}/engine/*.cc ${ROOT_DIR}/api/*.h ${ROOT_DIR}/api/*.cc
     ${ROOT_DIR}/figures/*.h ${ROOT_DIR}/figures/*.cc
     ${ROOT_DIR}/server/*.h ${ROOT_DIR}/server/*.cc ${ROOT_DIR}/client/*.h ${ROOT_DIR}/client/*.cc
     ${ROOT_DIR}/tools/*.h ${ROOT_DIR}/tools/*.cc)
set(nlopt_users "")
foreach(f ${sources})
  file(STRINGS ${ROOT_DIR}/${f} lines REGEX "^[ \t]*#[ \t]*include")
  foreach(line ${lines})
    string(REGEX REPLACE "^[ \t]*#[ \t]*include[ \t]*" "" inc "${line}")
    if(f MATCHES "^engine/")
      if(inc MATCHES "grpc|protobuf|\\.pb\\.h|sqlite3")
        violate(${f} ${inc} "the engine must not include gRPC, protobuf or SQLite headers")
      endif()
      if(inc MATCHES "^[<\"](api|server|client|tools)/")
        violate(${f} ${inc} "the engine must not include api/, server/, client/ or tools/")
      endif()
    endif()
    if(f MATCHES "^api/")
      if(inc MATCHES "^[<\"](server|client|tools)/|sqlite3|grpcpp|grpc\\.pb\\.h")
        violate(${f} ${inc} "api/ (the schema seam) must not include server/, client/, tools/, SQLite or gRPC")
      endif()
    endif()
    if(f MATCHES "^figures/")
      if(inc MATCHES "^[<\"](server|client|tools)/|sqlite3|grpcpp|grpc\\.pb\\.h")
        violate(${f} ${inc} "figures/ must not include server/, client/, tools/, SQLite or gRPC")
      endif()
    endif()
    if(f MATCHES "^(engine|api)/" AND inc MATCHES "^[<\"]figures/")
      violate(${f} ${inc} "engine/ and api/ must not include figures/")
    endif()
    if(f MATCHES "^(server|client)/" AND inc MATCHES "^[<\"]tools/hevsize_engine/")
      violate(${f} ${inc} "server/ and client/ must not include tools/hevsize_engine/ (the offline tool)")
    endif()
    if(f MATCHES "^(client|tools)/" AND inc MATCHES "^[<\"]server/")
      violate(${f} ${inc} "client/ and tools/ must not include server code")
    endif()
    if(f MATCHES "^server/" AND inc MATCHES "^[<\"]client/" AND NOT inc MATCHES "^[<\"]client/credentials\\.h[>\"]$")
      violate(${f} ${inc} "server/ may include from client/ only client/credentials.h")
    endif()
    if(f MATCHES "^server/")
      if(NOT f MATCHES "^server/([a-z_]+)/")
        violate(${f} ${inc} "every server source lives in a subsystem folder server/<subsystem>/")
      else()
        set(from ${CMAKE_MATCH_1})
        list(FIND server_subsystems ${from} known)
        if(known LESS 0)
          violate(${f} ${inc} "server/${from}/ is not a subsystem of rule 10 (${server_subsystems})")
        elseif(inc MATCHES "^[<\"]server/([a-z_]+)/")
          set(to ${CMAKE_MATCH_1})
          list(FIND allowed_${from} ${to} ok)
          if(ok LESS 0)
            list(JOIN allowed_${from} "," allowed_text)
            violate(${f} ${inc} "server/${from}/ may include only from server/{${allowed_text}}/ (layering of server/)")
          endif()
        elseif(inc MATCHES "^[<\"]server/[^/]+[>\"]$")
          violate(${f} ${inc} "server headers live in subsystem folders server/<subsystem>/")
        endif()
        if(inc MATCHES "^[<\"]server/store/sql/" AND NOT from STREQUAL "store")
          violate(${f} ${inc} "server/store/sql/ is the store's internals: only server/store/ may include it")
        endif()
      endif()
    endif()
    if(inc MATCHES "[<\"/]nlopt\\.hpp?[>\"]")
      list(APPEND nlopt_users ${f})
      if(NOT f STREQUAL NLOPT_ALLOWED)
        violate(${f} ${inc} "only ${NLOPT_ALLOWED} may include NLopt")
      endif()
    endif()
    if(inc MATCHES "[<\"/]httplib\\.h[>\"]" AND NOT f STREQUAL HTTPLIB_ALLOWED)
      violate(${f} ${inc} "only ${HTTPLIB_ALLOWED} may include httplib.h")
    endif()
    if(inc MATCHES "[<\"/]sqlite3\\.h[>\"]" AND NOT f MATCHES "${SQLITE_ALLOWED_REGEX}")
      violate(${f} ${inc} "only the store's SQL layer (${SQLITE_ALLOWED_REGEX}) may include sqlite3.h")
    endif()
  endforeach()
endforeach()

if(EXISTS ${ROOT_DIR}/client/CMakeLists.txt)
  file(STRINGS ${ROOT_DIR}/client/CMakeLists.txt client_cmake REGEX "target_link_libraries")
  foreach(line ${client_cmake})
    if(line MATCHES "hevsize_server|hevsize_store|hevsize_observability|hevsize_security|hevsize_evaluation|hevsize_study|hevsize_rpc|hevsize_http")
      violate("client/CMakeLists.txt" "${line}" "the client must not link server libraries")
    endif()
  endforeach()
endif()

if(violations)
  list(JOIN violations "\n  " text)
  message(FATAL_ERROR "include boundaries broken:\n  ${text}")
endif()
list(LENGTH sources n)
message(STATUS "include boundaries hold (${n} files)")
