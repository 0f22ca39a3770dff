# libFuzzer targets, one per reader: each fuzz/*_fuzz.cpp becomes an executable of the same name.
# Only with -DVIAFACE_FUZZ=ON and clang (tools/fuzz.sh configures build-fuzz that way). The
# base, corpus and codex libraries are then built with ASan + UBSan and fuzzer coverage
# instrumentation (base too: the binary container under the .codex reader lives there), so the
# sanitizers see inside our readers, not only at the entry points.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "VIAFACE_FUZZ needs clang (libFuzzer): configure with CC=clang CXX=clang++")
endif()

# UB aborts (no recovery), so libFuzzer records it as a crash.
set(VIAFACE_SANITIZE -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g)
foreach(library base corpus codex)
  target_compile_options(${library} PRIVATE ${VIAFACE_SANITIZE} -fsanitize=fuzzer-no-link)
  # Whatever links the library needs the sanitizer runtimes.
  target_link_options(${library} INTERFACE -fsanitize=address,undefined)
endforeach()

# Libraries a target needs beyond corpus (the readers' library), by target name.
set(VIAFACE_FUZZ_LIBS_vpt_fuzz codex)
set(VIAFACE_FUZZ_LIBS_codex_fuzz codex)

file(GLOB VIAFACE_FUZZ_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_fuzz.cpp)
set(VIAFACE_FUZZ_TARGETS "")
foreach(source ${VIAFACE_FUZZ_SOURCES})
  get_filename_component(target ${source} NAME_WE)
  add_executable(${target} ${source})
  target_compile_options(${target} PRIVATE ${VIAFACE_SANITIZE} -fsanitize=fuzzer)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(${target} PRIVATE corpus ${VIAFACE_FUZZ_LIBS_${target}})
  list(APPEND VIAFACE_FUZZ_TARGETS ${target})
endforeach()

# The seed corpus generator (an ordinary program, sanitized like the library it links).
add_executable(make_fuzz_seeds make_fuzz_seeds.cpp)
target_compile_options(make_fuzz_seeds PRIVATE ${VIAFACE_SANITIZE})
target_link_libraries(make_fuzz_seeds PRIVATE corpus codex)

add_custom_target(fuzz_targets DEPENDS ${VIAFACE_FUZZ_TARGETS} make_fuzz_seeds)
