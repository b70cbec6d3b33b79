# Writes OUTPUT, a C++ source defining `std::string_view NAMESPACE::SYMBOL` with the
# contents of INPUT, so a text file (the paper scenario) is part of the binary.
file(READ "${INPUT}" content)
set(delimiter "legsync_embedded")
string(FIND "${content}" ")${delimiter}\"" clash)
if(NOT clash EQUAL -1)
  message(FATAL_ERROR "${INPUT} contains the raw-string delimiter")
endif()
file(WRITE "${OUTPUT}.tmp"
     "// Generated from ${INPUT} by cmake/embed_text.cmake: do not edit.\n"
     "#include <string_view>\n"
     "namespace ${NAMESPACE} {\n"
     "extern const std::string_view ${SYMBOL};\n"
     "const std::string_view ${SYMBOL} = R\"${delimiter}(${content})${delimiter}\";\n"
     "}\n")
file(COPY_FILE "${OUTPUT}.tmp" "${OUTPUT}" ONLY_IF_DIFFERENT)
file(REMOVE "${OUTPUT}.tmp")
