#pragma once
// A small gnuplot driver for the plots (the CLI's and the diagnosis
// report's): the data go inline as gnuplot datablocks and the script through
// a pipe to gnuplot's stdin, so a plot
// leaves no file behind but the picture; every path is quoted for gnuplot.
#include <string>
#include <vector>

namespace nomoto {

class Gnuplot {
 public:
  /// A PNG of width x height pixels at `output`.
  explicit Gnuplot(const std::string& output, int width = 900, int height = 700);
  /// Defines datablock $name from columns of equal length (written with 10 digits).
  void data(const std::string& name, const std::vector<std::vector<double>>& columns,
            const std::vector<std::string>& labels = {});
  /// Appends one line of gnuplot commands.
  void line(const std::string& command);
  /// Runs gnuplot on the script; false (with a message on stderr) if it fails.
  bool run() const;
  /// `s` as a gnuplot single-quoted string.
  static std::string quote(const std::string& s);

 private:
  std::string output_;
  std::string script_;
};

}  // namespace nomoto
