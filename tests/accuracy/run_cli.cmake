# Runs one `voxlum accuracy` command line and checks its exit code, stdout and stderr.
# cmake -DVOXLUM=exe -DARGS="a|b|c" -DRC=n -DOUT=regex -DERR=regex -P run_cli.cmake
string(REPLACE "|" ";" args "${ARGS}")
execute_process(COMMAND ${VOXLUM} ${args} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
set(report "voxlum ${args}\nexit ${rc} (expected ${RC})\nstdout:\n${out}\nstderr:\n${err}")
if(NOT rc STREQUAL RC)
  message(FATAL_ERROR "wrong exit code: ${report}")
endif()
if(NOT out MATCHES "${OUT}")
  message(FATAL_ERROR "stdout does not match '${OUT}': ${report}")
endif()
if(NOT err MATCHES "${ERR}")
  message(FATAL_ERROR "stderr does not match '${ERR}': ${report}")
endif()
