#pragma once
// A file's Jacobian rows, each holding only the columns it touches. Private
// to src/ident/.
//
// A fit of many files and segments has hundreds of columns (each segment's
// initial state, each file's parameters) and a row touches some ten of them.
// The rows used to be dense, written zero-filled, concatenated and then
// transposed into the column-major Jacobian: a third of a diagnosis of six
// tank tests went there (perf). Now each file keeps its entries, and
// scatter() writes them once into the Jacobian's block of its rows.

#include <Eigen/Dense>
#include <cstdint>
#include <vector>

namespace nomoto::ident_detail {

class SparseRows {
 public:
  size_t rows() const { return start_.size() - 1; }
  void reserve(size_t rows, size_t per_row) {
    start_.reserve(rows + 1);
    col_.reserve(rows * per_row);
    val_.reserve(rows * per_row);
  }
  /// An entry of the row being written (a column may come twice: the values add).
  void add(size_t col, double v) {
    col_.push_back(static_cast<uint32_t>(col));
    val_.push_back(v);
  }
  /// Ends the row being written (with the entries added since the last end_row).
  void end_row() { start_.push_back(col_.size()); }
  void append(const SparseRows& o) {
    const size_t base = col_.size();
    col_.insert(col_.end(), o.col_.begin(), o.col_.end());
    val_.insert(val_.end(), o.val_.begin(), o.val_.end());
    for (size_t i = 1; i < o.start_.size(); ++i) start_.push_back(base + o.start_[i]);
  }
  /// Writes the rows into J's rows from `row0` on (those rows zeroed first).
  void scatter(Eigen::MatrixXd& J, Eigen::Index row0) const {
    const Eigen::Index n = static_cast<Eigen::Index>(rows());
    J.middleRows(row0, n).setZero();
    for (Eigen::Index i = 0; i < n; ++i)
      for (size_t k = start_[i]; k < start_[i + 1]; ++k) J(row0 + i, col_[k]) += val_[k];
  }

 private:
  std::vector<size_t> start_{0};  // row i: entries start_[i] .. start_[i + 1]
  std::vector<uint32_t> col_;
  std::vector<double> val_;
};

}  // namespace nomoto::ident_detail
