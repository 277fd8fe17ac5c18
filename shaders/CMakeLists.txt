# GLSL 4.50 -> SPIR-V (glslangValidator) -> a C++ array per stage, linked into sss_shaders.
# Shared code lives in *.glsl includes; each stage's includes are tracked with a depfile.
file(GLOB SSS_SHADER_SOURCES CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/*.vert ${CMAKE_CURRENT_SOURCE_DIR}/*.frag
     ${CMAKE_CURRENT_SOURCE_DIR}/*.comp)
set(generated)
set(decls "")
set(entries "")
foreach(src ${SSS_SHADER_SOURCES})
  get_filename_component(name ${src} NAME)
  string(REPLACE "." "_" sym ${name})
  set(out ${CMAKE_CURRENT_BINARY_DIR}/spv/${name}.h)
  add_custom_command(
    OUTPUT ${out}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_CURRENT_BINARY_DIR}/spv
    COMMAND ${GLSLANG_VALIDATOR} -V --target-env vulkan1.2 -I${CMAKE_CURRENT_SOURCE_DIR}
            --depfile ${out}.d --vn spv_${sym} -o ${out} ${src}
    DEPENDS ${src}
    DEPFILE ${out}.d
    COMMENT "glslang ${name}"
    VERBATIM)
  list(APPEND generated ${out})
  string(APPEND decls "#include \"spv/${name}.h\"\n")
  string(APPEND entries "    {\"${name}\", {spv_${sym}, sizeof(spv_${sym}) / sizeof(uint32_t)}},\n")
endforeach()
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/shader_table.cpp.in
"// Generated: every SPIR-V module of shaders/, by file name.\n#include <cstdint>\n#include <map>\n#include <span>\n#include <stdexcept>\n#include <string>\n${decls}\nnamespace sss::vkx {\nstd::span<const uint32_t> embeddedShader(const std::string& name) {\n  static const std::map<std::string, std::span<const uint32_t>> table = {\n${entries}  };\n  auto it = table.find(name);\n  if (it == table.end()) throw std::logic_error(\"no embedded shader named \" + name);\n  return it->second;\n}\n}  // namespace sss::vkx\n")
configure_file(${CMAKE_CURRENT_BINARY_DIR}/shader_table.cpp.in
               ${CMAKE_CURRENT_BINARY_DIR}/shader_table.cpp COPYONLY)
add_library(sss_shaders STATIC ${CMAKE_CURRENT_BINARY_DIR}/shader_table.cpp ${generated})
target_include_directories(sss_shaders PRIVATE ${CMAKE_CURRENT_BINARY_DIR})
