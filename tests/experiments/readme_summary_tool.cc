// readme_summary CLAIMS.json README.md: rewrites the README's reproduction summary (the block between
// its reproduce-summary markers) from a claims.json (experiments/reproduce/claims.h), atomically.
// A developer's tool, run by scripts/update_readme_summary.sh; claims_tests checks that the committed
// README is what it makes of docs/reproduction/claims.json.
#include <cstdio>
#include <exception>
#include <fstream>
#include <sstream>

#include "refshape/io/atomic_file.h"
#include "refshape/io/input_error.h"
#include "refshape/experiments/reproduce/claims.h"

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: readme_summary CLAIMS.json README.md\n");
    return 2;
  }
  try {
    std::ifstream f(argv[2], std::ios::binary);
    if (!f) throw refshape::io::InputError({argv[2], 0}, "cannot be read");
    std::stringstream readme;
    readme << f.rdbuf();
    const std::string summary = refshape::experiments::ReproductionSummaryMarkdown(argv[1]);
    refshape::io::WriteFileAtomically(argv[2],
                                      refshape::experiments::ReplaceReadmeSummary(readme.str(), summary, argv[2]));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "readme_summary: %s\n", e.what());
    return 2;
  }
  return 0;
}
