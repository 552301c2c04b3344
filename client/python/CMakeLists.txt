# The Python client (package hevsize): its protobuf and gRPC stubs are
# generated at build time from proto/hevsize/v1/*.proto (the same files and
# include path as hevsize_proto) into the build tree,
#   build/client/python/hevsize/v1/{design,sizing_service}_pb2{,_grpc}.py,
# never into the sources. The hand-written package is client/python/hevsize/;
# its __init__ extends the package path over every `hevsize` directory on
# sys.path, so PYTHONPATH=client/python:build/client/python imports both
# (`cmake --install build --component python` merges them into one tree).
#
# Debian: protobuf-compiler-grpc ships grpc_python_plugin; the run time is
# python3-grpcio, python3-protobuf (4.21 = protoc 3.21's generated code),
# python3-pandas and python3-matplotlib on /usr/bin/python3
# (deploy/install_deps.sh installs them).

find_program(HEVSIZE_GRPC_PYTHON_PLUGIN grpc_python_plugin)
# Debian's packages live in /usr/bin/python3's dist-packages: prefer it over
# a python3 earlier on PATH (pyenv, venv) that cannot import them.
if(EXISTS /usr/bin/python3)
  set(_hevsize_python3_default /usr/bin/python3)
else()
  find_program(_hevsize_python3_default python3)
endif()
set(HEVSIZE_PYTHON3 "${_hevsize_python3_default}" CACHE FILEPATH "Python 3 interpreter of the Python client's tests")

set(HEVSIZE_PYTHON_SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR})
set(HEVSIZE_PYTHON_STUB_DIR ${CMAKE_CURRENT_BINARY_DIR})
set(HEVSIZE_PYTHON_PROTO_ROOT ${PROJECT_SOURCE_DIR}/proto)

if(NOT HEVSIZE_GRPC_PYTHON_PLUGIN)
  message(WARNING "grpc_python_plugin not found (Debian: protobuf-compiler-grpc): "
                  "the Python client's stubs and tests are not built")
  return()
endif()

# The .proto files of hevsize_proto, as proto/CMakeLists.txt lists them.
get_directory_property(_hevsize_protos DIRECTORY ${HEVSIZE_PYTHON_PROTO_ROOT} DEFINITION HEVSIZE_PROTOS)
if(NOT _hevsize_protos)
  message(FATAL_ERROR "client/python: proto/CMakeLists.txt defines no HEVSIZE_PROTOS (add_subdirectory(proto) first)")
endif()
set(_hevsize_py_stubs)
foreach(proto ${_hevsize_protos})
  file(RELATIVE_PATH rel ${HEVSIZE_PYTHON_PROTO_ROOT} ${proto})
  string(REGEX REPLACE "\\.proto$" "" stem ${rel})
  set(outs ${HEVSIZE_PYTHON_STUB_DIR}/${stem}_pb2.py ${HEVSIZE_PYTHON_STUB_DIR}/${stem}_pb2_grpc.py)
  list(APPEND _hevsize_py_stubs ${outs})
  add_custom_command(
    OUTPUT ${outs}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${HEVSIZE_PYTHON_STUB_DIR}
    COMMAND protobuf::protoc --python_out=${HEVSIZE_PYTHON_STUB_DIR} --grpc_python_out=${HEVSIZE_PYTHON_STUB_DIR}
            --plugin=protoc-gen-grpc_python=${HEVSIZE_GRPC_PYTHON_PLUGIN}
            -I ${HEVSIZE_PYTHON_PROTO_ROOT} ${proto}
    DEPENDS ${proto} protobuf::protoc
    COMMENT "protoc (python) ${rel}")
endforeach()
# hevsize/v1 as a regular package (hevsize/ itself is the source package's).
set(_hevsize_py_init ${HEVSIZE_PYTHON_STUB_DIR}/hevsize/v1/__init__.py)
add_custom_command(
  OUTPUT ${_hevsize_py_init}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${HEVSIZE_PYTHON_STUB_DIR}/hevsize/v1
  COMMAND ${CMAKE_COMMAND} -E touch ${_hevsize_py_init}
  COMMENT "hevsize/v1/__init__.py (python stubs)")
add_custom_target(hevsize_python ALL DEPENDS ${_hevsize_py_stubs} ${_hevsize_py_init})

# `cmake --install build --component python [--prefix P]`: the package with
# its stubs, into P/${HEVSIZE_PYTHON_INSTALL_DIR}.
# Default: lib/python3.X/dist-packages of HEVSIZE_PYTHON3, which Debian's
# python3 searches under /usr/local (--prefix /usr/local).
set(_hevsize_python_version 3)
if(HEVSIZE_PYTHON3)
  execute_process(COMMAND ${HEVSIZE_PYTHON3} -c "import sys; print('%d.%d' % sys.version_info[:2])"
                  OUTPUT_VARIABLE _hevsize_python_version OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
endif()
set(HEVSIZE_PYTHON_INSTALL_DIR "lib/python${_hevsize_python_version}/dist-packages" CACHE PATH
    "Where `cmake --install --component python` puts the package hevsize (relative to the prefix)")
install(DIRECTORY ${HEVSIZE_PYTHON_SOURCE_DIR}/hevsize DESTINATION ${HEVSIZE_PYTHON_INSTALL_DIR}
        COMPONENT python EXCLUDE_FROM_ALL FILES_MATCHING PATTERN "*.py" PATTERN "__pycache__" EXCLUDE)
install(DIRECTORY ${HEVSIZE_PYTHON_STUB_DIR}/hevsize DESTINATION ${HEVSIZE_PYTHON_INSTALL_DIR}
        COMPONENT python EXCLUDE_FROM_ALL FILES_MATCHING PATTERN "*.py")

# Tests: unittest files in client/python/tests/, one per module, through
# HEVSIZE_PYTHON3 with the stubs and the package on PYTHONPATH. They exit 77
# (skipped, with a message) when a Python package is missing.
if(HEVSIZE_BUILD_TESTS AND HEVSIZE_PYTHON3)
  file(GLOB _hevsize_py_tests CONFIGURE_DEPENDS ${HEVSIZE_PYTHON_SOURCE_DIR}/tests/test_*.py)
  foreach(test_py ${_hevsize_py_tests})
    get_filename_component(name ${test_py} NAME_WE)
    set(test_name client_python_${name})
    add_test(NAME ${test_name}
      COMMAND ${CMAKE_COMMAND} -E env
              "PYTHONPATH=${HEVSIZE_PYTHON_SOURCE_DIR}:${HEVSIZE_PYTHON_STUB_DIR}"
              "HEVSIZE_SERVER_BIN=$<TARGET_FILE:hevsize-server>"
              PYTHONDONTWRITEBYTECODE=1 MPLBACKEND=Agg
              ${HEVSIZE_PYTHON3} ${test_py} -v)
    set_tests_properties(${test_name} PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120)
  endforeach()
endif()
