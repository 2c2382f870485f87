// Scenarios and evaluation results as bytes, for the ranks of an MPI job (`mpirun -n K
// cascade report`): the leader sends each rank its share of a batch and gathers the
// results. Every rank runs the same binary, so numbers travel as their bits and a report
// built from gathered results is the one a single process would write.
#pragma once

#include <string>

#include "cascade/eval/evaluation.h"

namespace cascade::eval {

/// Appends `scenario` to `out`.
void EncodeScenario(const Scenario& scenario, std::string* out);
/// Reads a scenario at `*at` and moves `*at` past it; false on bytes that end early or do
/// not hold one.
bool DecodeScenario(const std::string& bytes, size_t* at, Scenario* out);

/// Appends everything of `result` (summary, scenario as run, joints, time series, step samples).
void EncodeResult(const EvalResult& result, std::string* out);
bool DecodeResult(const std::string& bytes, size_t* at, EvalResult* out);

}  // namespace cascade::eval
