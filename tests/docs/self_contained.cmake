# The repository carries its own conventions: docs/CONVENTIONS.md exists and covers each convention the
# code relies on, and no source, build file or document points at a conventions file outside the clone.
# Run as: cmake -DSOURCE_DIR=<repo> -P self_contained.cmake
set(conventions "${SOURCE_DIR}/docs/CONVENTIONS.md")
if(NOT EXISTS "${conventions}")
  message(FATAL_ERROR "docs/CONVENTIONS.md is missing")
endif()
file(READ "${conventions}" text)
foreach(topic "theta1 is its absolute angle" "relative to link 1" "A1 = (0, 0) and A2 = (L0, 0)"
              "(+,+) = 0, (+,-) = 1, (-,+) = 2, (-,-) = 3" "posture +1 is index 0" "sign sin(theta4 - theta3)"
              "index_a = |sin(theta4 - theta3)|" "F(d) = c (f1 - d) / (f1 - f2)" "**inside**" "**outside**"
              "**composed**" "Where the paper differs" "L4 sin theta4" "L1 L3")
  string(FIND "${text}" "${topic}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "docs/CONVENTIONS.md does not state: ${topic}")
  endif()
endforeach()
file(GLOB_RECURSE files LIST_DIRECTORIES false
  "${SOURCE_DIR}/*.h" "${SOURCE_DIR}/*.cpp" "${SOURCE_DIR}/*.md" "${SOURCE_DIR}/*.txt" "${SOURCE_DIR}/*.toml"
  "${SOURCE_DIR}/*.sh" "${SOURCE_DIR}/*.in")
set(bad "")
foreach(f IN LISTS files)
  if(f MATCHES "/build[^/]*/" OR f MATCHES "/\\.git/" OR f MATCHES "self_contained\\.cmake$")
    continue()
  endif()
  file(STRINGS "${f}" hits REGEX "shared/SPEC|SPEC\\.md|shared/seed")
  if(hits)
    list(APPEND bad "${f}: ${hits}")
  endif()
endforeach()
if(bad)
  string(REPLACE ";" "\n" bad "${bad}")
  message(FATAL_ERROR "files that point outside the repository for conventions:\n${bad}")
endif()
message(STATUS "docs/CONVENTIONS.md present and complete; nothing points outside the clone")
