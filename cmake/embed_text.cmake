# Writes OUT, a C++ header defining `inline constexpr char NAME[]` with the text of IN, so that
# a template is part of the binary (no file to find at run time).
file(READ "${IN}" content)
string(FIND "${content}" ")EMBED\"" clash)
if(NOT clash EQUAL -1)
  message(FATAL_ERROR "${IN} contains the raw-string delimiter )EMBED\"")
endif()
file(WRITE "${OUT}.tmp" "// Generated from ${IN} by cmake/embed_text.cmake: do not edit.\n#pragma once\n\nnamespace anisofit {\ninline constexpr char ${NAME}[] = R\"EMBED(${content})EMBED\";\n}  // namespace anisofit\n")
file(RENAME "${OUT}.tmp" "${OUT}")
