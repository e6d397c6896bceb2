# inline_constants.cmake: cmake -DIN=ives.idl -DOUT=FILE -P inline_constants.cmake
# Writes the IDL with each module-level constant's uses (string<N>,
# sequence<T, N>, T name[N]) replaced by its value, so that fastddsgen 2.3,
# which leaves the constants unqualified in the code it generates ("'RUN_ID_MAX'
# was not declared in this scope"), generates code that compiles. The
# constants themselves stay declared: the types are the same.
file(READ ${IN} idl)
# (no trailing ';' in the pattern: CMake would split its matches as a list)
string(REGEX MATCHALL "const long [A-Z_0-9]+ = [0-9]+" consts "${idl}")
if(NOT consts)
  message(FATAL_ERROR "${IN}: no module-level constant found; is it the lab's IDL?")
endif()
foreach(c ${consts})
  string(REGEX REPLACE "const long ([A-Z_0-9]+) = ([0-9]+)" "\\1" name "${c}")
  string(REGEX REPLACE "const long ([A-Z_0-9]+) = ([0-9]+)" "\\2" value "${c}")
  string(REGEX REPLACE "<${name}>" "<${value}>" idl "${idl}")
  string(REGEX REPLACE "\\[${name}\\]" "[${value}]" idl "${idl}")
  string(REGEX REPLACE ", ${name}>" ", ${value}>" idl "${idl}")
endforeach()
file(WRITE ${OUT} "${idl}")
