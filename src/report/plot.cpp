#include "nomoto/report/plot.hpp"

#include <cstdio>
#include <sstream>

namespace nomoto {

Gnuplot::Gnuplot(const std::string& output, int width, int height) : output_(output) {
  std::ostringstream o;
  o << "set terminal pngcairo size " << width << "," << height << " noenhanced\nset output " << quote(output) << "\n";
  script_ = o.str();
}

std::string Gnuplot::quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("''") : std::string(1, c);
  return q + "'";
}

void Gnuplot::data(const std::string& name, const std::vector<std::vector<double>>& columns,
                   const std::vector<std::string>& labels) {
  std::ostringstream o;
  o.precision(10);
  o << "$" << name << " << EOD\n";
  const size_t n = columns.empty() ? 0 : columns.front().size();
  for (size_t i = 0; i < n; ++i) {
    for (size_t c = 0; c < columns.size(); ++c) o << (c ? " " : "") << columns[c][i];
    if (i < labels.size()) o << " " << labels[i];
    o << "\n";
  }
  o << "EOD\n";
  script_ += o.str();
}

void Gnuplot::line(const std::string& command) { script_ += command + "\n"; }

bool Gnuplot::run() const {
  FILE* p = popen("gnuplot", "w");
  if (!p) {
    std::fprintf(stderr, "nomoto: cannot start gnuplot (is it installed?)\n");
    return false;
  }
  std::fwrite(script_.data(), 1, script_.size(), p);
  const int rc = pclose(p);
  if (rc != 0) {
    std::fprintf(stderr, "nomoto: gnuplot failed (status %d) writing %s\n", rc, output_.c_str());
    return false;
  }
  return true;
}

}  // namespace nomoto
