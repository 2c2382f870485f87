// Drawing PNG plots with gnuplot: a script is written next to the data it reads, gnuplot
// runs it in that folder as a child process (no shell), and each plot it draws to
// `<name>.part` is renamed into place only when gnuplot succeeded, so a failed or
// interrupted plot never leaves a half-written PNG.
#pragma once

#include <string>
#include <vector>

namespace cascade::io {

/// A gnuplot string literal: single quotes, no escapes inside, '' stands for one quote.
std::string GnuplotQuote(const std::string& s);

/// Gnuplot commands that select a PNG terminal of the given size (pngcairo when present).
std::string GnuplotPngTerminal(int width, int height);

/// Runs `gnuplot <script>` with `folder` as its working directory. The script must write
/// each plot of `outputs` (file names relative to `folder`) to `<output>.part`; on success
/// those are renamed to `<output>`. On failure every `.part` is removed and `*error` is
/// one line: gnuplot missing, or gnuplot's first error message.
bool RunGnuplot(const std::string& folder, const std::string& script, const std::vector<std::string>& outputs,
                std::string* error);

}  // namespace cascade::io
