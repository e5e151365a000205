# Google Benchmark suite: `kincal_bench`. scripts/run-benchmarks.sh builds and runs it and
# writes the table of docs/performance.md.
find_package(benchmark REQUIRED)
find_package(Threads REQUIRED)

add_executable(kincal_bench
  kincal_benchmarks.cpp
  allocation_counter.cpp
)
target_link_libraries(kincal_bench PRIVATE kincal::kincal benchmark::benchmark Threads::Threads
                      ${LAPACKE_LIBRARY} LAPACK::LAPACK kincal_warnings)
# The singular-value benchmarks time kincal's private LAPACK call (src/identify/detail/) against
# LAPACK's other driver and Eigen's SVDs.
target_include_directories(kincal_bench PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_include_directories(kincal_bench SYSTEM PRIVATE ${LAPACKE_INCLUDE_DIR})
