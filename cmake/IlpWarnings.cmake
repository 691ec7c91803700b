# ilp_set_warnings(target): the project's warning set; -Werror when ILP_WERROR (CI) is on.
function(ilp_set_warnings target)
  target_compile_options(${target} PRIVATE
    $<$<COMPILE_LANGUAGE:CXX>:-Wall -Wextra -Wshadow=local -Wnon-virtual-dtor -Wno-unused-parameter>
    $<$<COMPILE_LANGUAGE:C>:-Wall -Wextra>)
  if(ILP_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()
