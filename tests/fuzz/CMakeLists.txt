# libFuzzer targets, clang only: configure with -DCMAKE_C_COMPILER=clang -DSTRIDE_FUZZ=ON.
# They compile the parser sources directly so that only they carry the fuzzer instrumentation.
set(STRIDE_FUZZ_FLAGS -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all
                      -fno-omit-frame-pointer)
add_executable(fuzz_bvh fuzz_bvh.c ${PROJECT_SOURCE_DIR}/core/bvh.c
                        ${PROJECT_SOURCE_DIR}/core/status.c)
target_include_directories(fuzz_bvh PRIVATE ${PROJECT_SOURCE_DIR}/core)
target_compile_options(fuzz_bvh PRIVATE ${STRIDE_FUZZ_FLAGS})
target_link_options(fuzz_bvh PRIVATE ${STRIDE_FUZZ_FLAGS})
target_link_libraries(fuzz_bvh PRIVATE m stride_warnings)
