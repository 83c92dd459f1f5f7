#pragma once
// The comparison's text table and plots, shared by `nomoto compare` and
// `nomoto fit --validate`.
#include <cstdio>
#include <string>

#include "nomoto/ident/compare.hpp"

namespace nomoto::cli {

void print_comparison(FILE* out, const Comparison& c);
/// One PNG per file: prefix + the file's stem + ".png".
void plot_comparison(const Comparison& c, const std::string& prefix, FILE* out);

}  // namespace nomoto::cli
