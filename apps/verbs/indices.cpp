// nomoto indices: Fujino & Motora Table 2 hydrodynamic derivatives to the
// nondimensional indices T1', T2', T3', K'.
//
//   derivatives TOML --> indices_from_derivatives --> report, JSON
#include <cstdio>

#include "../cli_common.hpp"
#include "../verb.hpp"
#include "nomoto/io/derivatives_file.hpp"
#include "nomoto/report/json.hpp"

namespace nomoto::cli {
namespace {

class IndicesVerb final : public Verb {
 public:
  CLI::App* add(CLI::App& app) override {
    auto* indices = app.add_subcommand("indices", "Fujino Table 2 hydrodynamic derivatives to T1', T2', T3', K'");
    indices->add_option("--derivatives", file_, "TOML file of the derivatives (x 1e-3; a bare name is looked up as --ship is)")->required();
    indices->add_option("--json", json_, "print the indices as JSON (to FILE if given; '-' or nothing: stdout)")
        ->expected(0, 1)
        ->default_str("-")
        ->check(output_file());
    return indices;
  }

  int run() override {
    // (a bare name is found where the ship files are, as --ship is)
    const auto ix = indices_from_derivatives(load_derivatives(find_ship_file(file_)));
    FILE* out = json_ == "-" ? stderr : stdout;
    std::fprintf(out, "%s (Fujino & Motora 1970 Table 2 form)\n", file_.c_str());
    std::fprintf(out, "  T1' = %.6g\n  T2' = %.6g\n  T3' = %.6g\n  K'  = %.6g\n", ix.T1, ix.T2, ix.T3, ix.K);
    if (ix.T1 < 0) std::fprintf(out, "  T1' < 0: the ship is course-unstable\n");
    nlohmann::json j = to_json(ix);
    j["file"] = file_;
    write_json(j, json_);
    return 0;
  }

 private:
  std::string file_, json_;
};

}  // namespace

NOMOTO_REGISTER_VERB(indices, 20, IndicesVerb);

}  // namespace nomoto::cli
