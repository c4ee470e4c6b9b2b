# check_programs_cli.cmake: every program in build/bin keeps the README's promise for its
# command line: `--help` prints its usage on stdout and exits 0 without doing anything else,
# and an option it does not know is one line on stderr and exit 2 (a bad command line).
# A bench tool that took `--help` for a count, or answered a typo with its whole usage,
# failed this.
# Usage: cmake -DBIN=<build/bin> -P check_programs_cli.cmake (every blobcast-* there)
include(${CMAKE_CURRENT_LIST_DIR}/check_report.cmake)
file(GLOB PROGRAMS ${BIN}/blobcast-*)
list(LENGTH PROGRAMS nprog)
check_inputs(${nprog} 10 "only ${nprog} programs in ${BIN}")
foreach(p ${PROGRAMS})
  get_filename_component(name ${p} NAME)
  execute_process(COMMAND ${p} --help RESULT_VARIABLE rc OUTPUT_VARIABLE out
    ERROR_VARIABLE err TIMEOUT 20)
  if(NOT rc EQUAL 0)
    check_offence("${name} --help: exit ${rc}, want 0 (stderr: ${err})")
  elseif(NOT out MATCHES "usage")
    check_offence("${name} --help: no usage on stdout (stdout: '${out}', stderr: '${err}')")
  elseif(NOT err STREQUAL "")
    check_offence("${name} --help: wrote to stderr: ${err}")
  endif()
  execute_process(COMMAND ${p} --no-such-option RESULT_VARIABLE rc OUTPUT_VARIABLE out
    ERROR_VARIABLE err TIMEOUT 20)
  string(REGEX MATCHALL "\n" nl "${err}")
  list(LENGTH nl lines)
  if(NOT rc EQUAL 2)
    check_offence("${name} --no-such-option: exit ${rc}, want 2 (stderr: ${err})")
  elseif(NOT lines EQUAL 1 OR NOT err MATCHES "no-such-option")
    check_offence("${name} --no-such-option: want one line naming the option, got ${lines}: ${err}")
  endif()
endforeach()
check_end("program(s) without a working --help or a one-line usage error"
  "${nprog} programs: --help on stdout with exit 0, an unknown option one line and exit 2")
