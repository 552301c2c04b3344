# The Octave/MATLAB toolbox (plain .m files over `hevsize --json`; nothing to
# build). Its tests run under octave-cli (Debian octave, which
# deploy/install_deps.sh installs; without it they are skipped with a
# message) against real servers on 127.0.0.1 (tests/run_octave.py): the
# toolbox's checks (tests/test_*.m) and the walkthrough
# docs/tutorial/from-matlab.md run as written (its ```matlab blocks).
if(HEVSIZE_BUILD_TESTS AND HEVSIZE_PYTHON3)
  find_program(HEVSIZE_OCTAVE octave-cli)
  set(_hevsize_octave_env
      "HEVSIZE_SERVER_BIN=$<TARGET_FILE:hevsize-server>"
      "HEVSIZE_CLI=$<TARGET_FILE:hevsize>"
      PYTHONDONTWRITEBYTECODE=1)
  if(HEVSIZE_OCTAVE)
    list(APPEND _hevsize_octave_env "HEVSIZE_OCTAVE=${HEVSIZE_OCTAVE}")
  endif()
  set(_hevsize_runner ${CMAKE_CURRENT_SOURCE_DIR}/tests/run_octave.py)
  file(GLOB _hevsize_octave_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_*.m)
  set(_hevsize_octave_names)
  foreach(test_m ${_hevsize_octave_tests})
    get_filename_component(name ${test_m} NAME_WE)
    add_test(NAME client_matlab_${name}
      COMMAND ${CMAKE_COMMAND} -E env ${_hevsize_octave_env} ${HEVSIZE_PYTHON3} ${_hevsize_runner} ${test_m})
    list(APPEND _hevsize_octave_names client_matlab_${name})
  endforeach()
  add_test(NAME client_matlab_docs_walkthrough
    COMMAND ${CMAKE_COMMAND} -E env ${_hevsize_octave_env} ${HEVSIZE_PYTHON3} ${_hevsize_runner}
            --doc ${PROJECT_SOURCE_DIR}/docs/tutorial/from-matlab.md)
  set_tests_properties(${_hevsize_octave_names} client_matlab_docs_walkthrough
                       PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
endif()
