# Google Benchmark suite: `kincal_bench`. scripts/run-benchmarks.sh builds and runs it and
# writes the table of docs/performance.md.
find_package(benchmark REQUIRED)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(LAPACKE REQUIRED IMPORTED_TARGET lapacke)
find_package(LAPACK REQUIRED)

add_executable(kincal_bench
  kincal_benchmarks.cpp
  allocation_counter.cpp
)
target_link_libraries(kincal_bench PRIVATE kincal::kincal benchmark::benchmark Threads::Threads
                      PkgConfig::LAPACKE LAPACK::LAPACK kincal_warnings)
# The singular-value benchmarks time kincal's private SVD (src/identify/detail/).
target_include_directories(kincal_bench PRIVATE ${PROJECT_SOURCE_DIR}/src)
