# Evolution Strategies on plain vectors of doubles: no MuJoCo, robot or threading
# dependency, so the optimizer can be tested on standard functions alone.
add_library(cascade_es evolution_strategy.cc)
target_include_directories(cascade_es PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_compile_features(cascade_es PUBLIC cxx_std_20)
target_link_libraries(cascade_es PRIVATE cascade_warnings)
