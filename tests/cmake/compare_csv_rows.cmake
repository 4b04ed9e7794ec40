# Checks that every row of SUBSET (a CSV written by vpsc-eval-occlusion with a selection of scenes and
# trials) whose line contains FILTER appears identically in FULL. Usage:
#   cmake -DFULL=a.csv -DSUBSET=b.csv -DFILTER=",box," -P compare_csv_rows.cmake
file(STRINGS "${FULL}" full_rows)
file(STRINGS "${SUBSET}" subset_rows)
list(FILTER subset_rows INCLUDE REGEX "${FILTER}")
list(LENGTH subset_rows count)
if(count EQUAL 0)
  message(FATAL_ERROR "no rows matching '${FILTER}' in ${SUBSET}")
endif()
foreach(row IN LISTS subset_rows)
  list(FIND full_rows "${row}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "row of ${SUBSET} not in ${FULL}:\n${row}")
  endif()
endforeach()
message(STATUS "${count} rows of ${SUBSET} match ${FULL}")
