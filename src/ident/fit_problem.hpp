#pragma once
// The fit's problem, private to src/ident/: the files, which parameters are
// estimated (shared, per file, held), their bounds and scales, and the
// layout of the estimated vector theta with the initial states.
#include <Eigen/Dense>
#include <cstddef>
#include <utility>
#include <vector>

#include "fit_data.hpp"
#include "norrbin.hpp"

namespace nomoto::ident_detail {

struct Problem {
  Problem(const Model& m, const FitOptions& o) : model(m), opt(o) {}
  const Model& model;
  std::vector<Prepared> files;
  FitOptions opt;
  std::vector<size_t> free;          // model parameter indices estimated, shared by all files
  std::vector<size_t> pf;            // model parameter indices estimated per file
  std::vector<bool> is_fixed;
  size_t n_ic = 0;                   // per file: psi offset, r0, (rdot0)
  bool ic = true;
  std::vector<double> lower, upper;  // bounds of the model params
  std::vector<double> scale;         // pbar
  long simulations = 0;
  bool linear = false;               // exact discretisation instead of CVODES (linear_fit.hpp)
  int iK = 0, iT1 = 1, iT2 = -1, iT3 = -1, ibias = -1, idelay = -1;  // parameter indices of the linear form
  Norrbin norrbin;                   // K, T, p estimated as 1/T, K/T, p/T (struct Norrbin)

  /// Multiple shooting with continuity (Shooting::kContinuity): each segment
  /// its own estimated initial state, the segments joined by penalties.
  bool cont = false;
  std::vector<size_t> nseg;    // per file: initial states estimated (0, 1, or one per segment)
  std::vector<size_t> nblk;    // per file: initial states held in `ics` (at least 1)
  std::vector<size_t> off;     // per file: theta index of its block
  std::vector<size_t> ic_off;  // per file: index of its first initial state in `ics` (in states)
  std::vector<size_t> extra;   // per file: continuity rows after its sample rows (set by evaluate)
  size_t nth_ = 0;

  /// The theta layout for the current mode (after files, ic, cont are set).
  void layout() {
    nseg.assign(files.size(), 0);
    nblk.assign(files.size(), 1);
    off.assign(files.size(), 0);
    ic_off.assign(files.size(), 0);
    extra.assign(files.size(), 0);
    size_t at = free.size(), ic_at = 0;
    for (size_t f = 0; f < files.size(); ++f) {
      if (cont) nblk[f] = segments_of(f).size();
      nseg[f] = cont ? nblk[f] : (ic ? 1 : 0);
      off[f] = at;
      ic_off[f] = ic_at;
      at += nseg[f] * n_ic + pf.size();
      ic_at += nblk[f];
    }
    nth_ = at;
  }
  std::vector<std::pair<size_t, size_t>> segments_of(size_t f) const;
  size_t nfree_model() const { return free.size(); }
  // theta = [shared free parameters | per file: (initial states), per-file parameters]
  size_t ntheta() const { return nth_; }
  size_t th_ic(size_t f, size_t j, size_t seg = 0) const { return off[f] + seg * n_ic + j; }
  size_t th_pf(size_t f, size_t k) const { return off[f] + nseg[f] * n_ic + k; }
  /// Index in `ics` of initial-state value j of segment seg of file f.
  size_t ic_at(size_t f, size_t j, size_t seg = 0) const { return (ic_off[f] + seg) * n_ic + j; }
  size_t num_ics() const { return files.empty() ? 0 : (ic_off.back() + nblk.back()) * n_ic; }
  /// theta from the model parameters mp, the initial states and the per-file values.
  Eigen::VectorXd pack(const std::vector<double>& mp, const std::vector<double>& ics,
                       const std::vector<double>& pfv) const;
  /// theta back into them, each bounded value clamped to its bounds; what
  /// theta does not hold comes from mp0, ics0, pfv0.
  void unpack(const Eigen::VectorXd& th, const std::vector<double>& mp0, const std::vector<double>& ics0,
              const std::vector<double>& pfv0, std::vector<double>* m, std::vector<double>* ic,
              std::vector<double>* pv) const;
  /// The model parameters of file f: the shared ones with its per-file values.
  std::vector<double> file_params(const std::vector<double>& mp, const std::vector<double>& pfv, size_t f) const {
    std::vector<double> m = mp;
    for (size_t k = 0; k < pf.size(); ++k) m[pf[k]] = pfv[f * pf.size() + k];
    return m;
  }
};

/// The shooting segments of a file, [start sample, end sample): the whole run,
/// or segments of segment_s seconds (no stub of fewer than 20 samples at the end).
std::vector<std::pair<size_t, size_t>> shooting_segments(const Prepared& d, bool multiple, double segment_s);

/// Where a fit starts: the model's parameters (in the fit's coordinates:
/// Norrbin's where P.norrbin is on), the initial states, the per-file values
/// (file-major), and the summary of the data the starts came from.
struct FitStart {
  std::vector<double> mp, ics, pfv;
  DataSummary summary;
};

/// Sets up P (its files prepared from `series`) for a fit with P.opt:
/// the criterion `how` (single, multiple or continuity; never auto), every
/// parameter held at `fixed_params` when given. Throws
/// std::invalid_argument naming an unknown or misused parameter.
FitStart set_up(Problem& P, const std::vector<TimeSeries>& series, const std::vector<double>* fixed_params,
                Shooting how);

}  // namespace nomoto::ident_detail
