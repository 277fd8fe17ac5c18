# cmake -DIN=file -DOUT=out.cpp -DSYMBOL=name -P embed_file.cmake
file(READ ${IN} hex HEX)
string(LENGTH "${hex}" hexlen)
math(EXPR size "${hexlen} / 2")
string(REGEX REPLACE "([0-9a-f][0-9a-f])" "'\\\\x\\1'," bytes "${hex}")
file(WRITE ${OUT}
"// Generated from ${IN}; do not edit.\n#include <string_view>\nnamespace sss::embedded {\n"
"static const char k_${SYMBOL}[] = {${bytes} 0};\n"
"std::string_view ${SYMBOL}() { return {k_${SYMBOL}, ${size}}; }\n}\n")
