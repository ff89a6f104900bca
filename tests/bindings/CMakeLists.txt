# Tests of the generated Python and Java LCM types and of examples/python/decode_lcm_log.py.
find_program(VCALIB_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH DOC "python3 for the bindings tests (Debian's first)")
find_program(VCALIB_PYTHON3 python3)
if(NOT VCALIB_PYTHON3)
  message(WARNING "python3 not found: the bindings tests are not registered (scripts/install-deps.sh installs it)")
  return()
endif()
set(_here ${CMAKE_CURRENT_SOURCE_DIR})
set(_work ${CMAKE_CURRENT_BINARY_DIR})
set(_example ${PROJECT_SOURCE_DIR}/examples/python/decode_lcm_log.py)

# The generated package needs nothing but the standard library (Debian 12 has no python3-lcm).
add_test(NAME bindings.PythonTypesNeedOnlyTheStandardLibrary
         COMMAND ${VCALIB_PYTHON3} ${_here}/check_python_stdlib_only.py ${VCALIB_PYTHON_DIR})

# A short simulated replay writes an LCM log and its result JSON; the example decodes the log.
add_test(NAME bindings.ReplayWritesLcmLog
         COMMAND $<TARGET_FILE:vcalib> replay --config ${_here}/sim_drive.yaml
                 --lcm-log ${_work}/replay.lcm --output ${_work}/replay.json)
set_tests_properties(bindings.ReplayWritesLcmLog PROPERTIES FIXTURES_SETUP bindings_replay_log)
add_test(NAME bindings.PythonExampleDecodesReplayLog
         COMMAND ${VCALIB_PYTHON3} ${_here}/check_decode_lcm_log.py replay ${_example}
                 ${VCALIB_PYTHON_DIR} ${_work}/replay.lcm ${_work}/replay.json bind)
set_tests_properties(bindings.PythonExampleDecodesReplayLog PROPERTIES FIXTURES_REQUIRED bindings_replay_log)

# vcalibd's runtime (`vcalib simulate`) on the same drive, publishing to an LCM log file:
# status_t messages too.
file(READ ${_here}/sim_drive.yaml _drive)
string(REPLACE "lcm_url: \"memq://\"" "lcm_url: \"file://${_work}/vcalibd.lcm?mode=w\"" _drive "${_drive}")
file(WRITE ${_work}/vcalibd.yaml "${_drive}")
add_test(NAME bindings.PythonExampleDecodesVcalibdLog
         COMMAND sh -c "rm -f \"$2\" && \"$1\" simulate --quiet --config \"$3\" && \"$4\" \"$5\" vcalibd \"$6\" \"$7\" \"$2\" bind"
                 sh $<TARGET_FILE:vcalib> ${_work}/vcalibd.lcm ${_work}/vcalibd.yaml
                 ${VCALIB_PYTHON3} ${_here}/check_decode_lcm_log.py ${_example} ${VCALIB_PYTHON_DIR})

set(_tests bindings.PythonTypesNeedOnlyTheStandardLibrary bindings.ReplayWritesLcmLog
           bindings.PythonExampleDecodesReplayLog bindings.PythonExampleDecodesVcalibdLog)

# The jar: lcm-spy's own type lookup (lcm.spy.LCMTypeDatabase, which scans $CLASSPATH) finds
# every vcalib type by fingerprint, and decodes the replay's log with them.
if(VCALIB_JAVA_ENABLED)
  add_test(NAME bindings.JavaJarDecodesReplayLogAsLcmSpyWould
           COMMAND ${CMAKE_COMMAND} -E env CLASSPATH=${VCALIB_JAVA_JAR}
                   ${Java_JAVA_EXECUTABLE} -Djava.awt.headless=true -cp ${VCALIB_LCM_JAR}
                   ${_here}/LcmSpyTypesSmoke.java ${_work}/replay.lcm bind)
  set_tests_properties(bindings.JavaJarDecodesReplayLogAsLcmSpyWould PROPERTIES FIXTURES_REQUIRED bindings_replay_log)
  list(APPEND _tests bindings.JavaJarDecodesReplayLogAsLcmSpyWould)
endif()
set_tests_properties(${_tests} PROPERTIES LABELS bindings TIMEOUT 300)
