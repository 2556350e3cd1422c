# Generates a C++ source defining ncp::detail::embedded_files(): every file under the given
# directories as {"<dir>/<name>", contents}. Regenerated when a file changes.
function(ncp_embed_files output)
  set(inputs)
  foreach(dir IN LISTS ARGN)
    file(GLOB files CONFIGURE_DEPENDS ${dir}/*)
    list(APPEND inputs ${files})
  endforeach()
  string(REPLACE ";" "|" joined "${inputs}")
  set(script ${CMAKE_SOURCE_DIR}/cmake/write_embedded.cmake)
  add_custom_command(OUTPUT ${output}
    COMMAND ${CMAKE_COMMAND} -DOUTPUT=${output} "-DINPUTS=${joined}" -P ${script}
    VERBATIM
    DEPENDS ${inputs} ${script}
    COMMENT "Embedding circuits and tasks")
  set(NCP_EMBEDDED_SOURCE ${output} PARENT_SCOPE)
endfunction()
