// The report's suites, in the order of the page and of report.json.
#pragma once

#include <memory>
#include <vector>

#include "cascade/eval/suite.h"

namespace cascade::eval {

/// Every suite of the report with its defaults for `settings`.
std::vector<std::unique_ptr<Suite>> ReportSuites(const SuiteSettings& settings);

}  // namespace cascade::eval
