add_executable(bench_diffusion bench_diffusion.cpp)
target_link_libraries(bench_diffusion PRIVATE hqd)
target_compile_options(bench_diffusion PRIVATE -Wall -Wextra)
