# The viaface CLI: parse, call synth, report. Errors are caught once, in main.cpp.
add_executable(viaface
  main.cpp
  progress.cpp
  bench_machine.cpp
  command_animate.cpp
  command_face.cpp
  command_assets.cpp
  command_bench.cpp
  command_demo.cpp
  command_corpus.cpp
  command_viapoint.cpp
  command_codex.cpp
  command_bench_codex.cpp
  command_say.cpp
  command_acoustics.cpp
  command_export.cpp
  command_batch.cpp
  export_options.cpp)
target_link_libraries(viaface PRIVATE synth CLI11::CLI11 nlohmann_json::nlohmann_json)
set_target_properties(viaface PROPERTIES OUTPUT_NAME viaface)
# CLI11 2.1 is header-only and costs ~9 s of compiler time in every file that includes it (its
# virtual functions are emitted in each): a unity build of two batches compiles it twice
# instead of twelve times (measured: see the README's build figures).
set_target_properties(viaface PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 8)
