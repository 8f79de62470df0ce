# Every doctest test case must run as its own ctest test. doctest_discover_tests hands each name to
# CMake as one list item, so a ';' in a name splits it into names that match no test case (and an
# unbalanced '[' or ']' merges names, as CMake does not split a list inside brackets); ctest then
# reports those as passed without running anything. A name that starts with "[doctest]" is taken
# for doctest's own output and dropped. This lists every test case (the skipped ones too) and fails
# on such a name. Run with -DEXE=<the doctest binary>.
execute_process(COMMAND "${EXE}" --list-test-cases --no-skip=true --no-version=true
                OUTPUT_VARIABLE listing RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "${EXE} --list-test-cases exited with ${rc}")
endif()
# Protect what CMake's lists would read as separators or brackets before splitting into lines.
string(REPLACE ";" "<SEMICOLON>" listing "${listing}")
string(REPLACE "[" "<LB>" listing "${listing}")
string(REPLACE "]" "<RB>" listing "${listing}")
string(REPLACE "\n" ";" lines "${listing}")
set(count 0)
set(bad "")
foreach(line IN LISTS lines)
  if(line MATCHES "^=+$" OR line STREQUAL "" OR line STREQUAL "<LB>doctest<RB> listing all test case names"
     OR line MATCHES "^<LB>doctest<RB> unskipped test cases passing the current filters: [0-9]+$")
    continue()
  endif()
  math(EXPR count "${count} + 1")
  string(REGEX MATCHALL "<LB>" opening "${line}")
  string(REGEX MATCHALL "<RB>" closing "${line}")
  list(LENGTH opening n_open)
  list(LENGTH closing n_close)
  if(line MATCHES "<SEMICOLON>" OR NOT n_open EQUAL n_close OR line MATCHES "^<LB>doctest<RB>")
    string(REPLACE "<SEMICOLON>" "';'" line "${line}")
    string(REPLACE "<LB>" "'['" line "${line}")
    string(REPLACE "<RB>" "']'" line "${line}")
    string(APPEND bad "\n  ${line}")
  endif()
endforeach()
if(count LESS 100)
  message(FATAL_ERROR "only ${count} test cases listed by ${EXE}: the listing's format changed?")
endif()
if(NOT bad STREQUAL "")
  message(FATAL_ERROR "test case names ctest would split, merge or drop (a ';', an unbalanced bracket, "
                      "a leading [doctest]), so that they would pass without running:${bad}")
endif()
message(STATUS "${count} test case names, all safe for ctest")
