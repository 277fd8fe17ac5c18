# Embedding files into binaries, so nothing (shaders, schema, teapot) is looked up at run time.

# sss_embed_text(<out.cpp> <file> <symbol>): defines `std::string_view <symbol>()` in namespace
# sss::embedded returning the file's bytes. Regenerated when the file changes.
function(sss_embed_text out file symbol)
  add_custom_command(
    OUTPUT ${out}
    COMMAND ${CMAKE_COMMAND} -DIN=${file} -DOUT=${out} -DSYMBOL=${symbol}
            -P ${CMAKE_SOURCE_DIR}/cmake/embed_file.cmake
    DEPENDS ${file} ${CMAKE_SOURCE_DIR}/cmake/embed_file.cmake
    COMMENT "Embedding ${file}"
    VERBATIM)
endfunction()
