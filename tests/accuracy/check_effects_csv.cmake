# The CSV of a quick accuracy run of a shaded scene lists the effect settings: every
# gradient precision the sweep tries, each a row of kind "effects" with its label.
file(STRINGS ${CSV} rows)
foreach(bits 2 4 6)
  set(found 0)
  foreach(r IN LISTS rows)
    if(r MATCHES "^[0-9]+,effects,\"[^\"]*gradient_bits=${bits}")
      set(found 1)
    endif()
  endforeach()
  if(NOT found)
    message(FATAL_ERROR "${CSV}: no effects row with gradient_bits=${bits}")
  endif()
endforeach()
