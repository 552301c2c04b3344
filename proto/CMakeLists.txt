# Generated protobuf/gRPC code only. The service arrives with the server issue;
# until then this target compiles the wire types that mirror the engine's
# design variables, so the toolchain is exercised from the start.
find_package(Protobuf REQUIRED)
set(HEVSIZE_PROTOS ${CMAKE_CURRENT_SOURCE_DIR}/hevsize/v1/design.proto)
set(HEVSIZE_PROTO_OUT ${CMAKE_CURRENT_BINARY_DIR})
set(HEVSIZE_PROTO_SRCS)
foreach(proto ${HEVSIZE_PROTOS})
  file(RELATIVE_PATH rel ${CMAKE_CURRENT_SOURCE_DIR} ${proto})
  string(REGEX REPLACE "\\.proto$" "" stem ${rel})
  list(APPEND HEVSIZE_PROTO_SRCS ${HEVSIZE_PROTO_OUT}/${stem}.pb.cc)
  add_custom_command(
    OUTPUT ${HEVSIZE_PROTO_OUT}/${stem}.pb.cc ${HEVSIZE_PROTO_OUT}/${stem}.pb.h
    COMMAND protobuf::protoc --cpp_out=${HEVSIZE_PROTO_OUT} -I ${CMAKE_CURRENT_SOURCE_DIR} ${proto}
    DEPENDS ${proto} protobuf::protoc
    COMMENT "protoc ${rel}")
endforeach()
add_library(hevsize_proto STATIC ${HEVSIZE_PROTO_SRCS})
target_include_directories(hevsize_proto PUBLIC ${HEVSIZE_PROTO_OUT})
target_link_libraries(hevsize_proto PUBLIC protobuf::libprotobuf)
