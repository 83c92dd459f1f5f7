// One parser for every number on a command line (numbers.hpp).
#include "numbers.hpp"

#include <cmath>
#include <cstdlib>
#include <set>

#include "nomoto/core/format.hpp"

namespace nomoto::cli {
namespace {

std::string trimmed(const std::string& s) {
  const size_t a = s.find_first_not_of(" \t\r\n"), b = s.find_last_not_of(" \t\r\n");
  return a == std::string::npos ? std::string() : s.substr(a, b - a + 1);
}

std::string show(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

}  // namespace

std::string number_error(const std::string& raw, bool integer, double* value) {
  const std::string s = trimmed(raw);
  if (s.empty()) return "an empty value: give a number";
  double v = 0;
  if (parse_decimal(s, &v, integer)) {
    if (value) *value = v;
    return "";
  }
  // (a decimal number too large for a double, 1e999, says so)
  const bool huge = !integer && s.find_first_not_of("+-.0123456789eE") == std::string::npos &&
                    std::isinf(std::strtod(s.c_str(), nullptr));
  return huge ? "'" + raw + "' is not a finite number"
              : "'" + raw + "' is not a " + (integer ? "whole decimal number" : "decimal number") +
                    " (no hex, nan, inf or units)";
}

void guard_numbers(CLI::App& app) {
  static const std::set<std::string> numeric = {"FLOAT", "INT", "UINT", "NUMBER", "INT64", "UINT64"};
  for (CLI::Option* o : app.get_options()) {
    const std::string type = o->get_type_name();
    if (!numeric.count(type)) continue;
    const bool integer = type != "FLOAT" && type != "NUMBER";
    const std::string name = integer ? "nomoto-integer" : "nomoto-number";
    bool guarded = false;
    try {
      guarded = o->get_validator(name) != nullptr;
    } catch (const CLI::OptionNotFound&) {
    }
    if (guarded) continue;
    CLI::Validator v([integer](std::string& text) { return number_error(text, integer); }, "", name);
    o->check(v);
  }
  for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) guard_numbers(*sub);
}

CLI::Validator number_in(double lo, double hi, bool lo_open) {
  return CLI::Validator(
      [lo, hi, lo_open](std::string& text) {
        double v = 0;
        if (std::string e = number_error(text, false, &v); !e.empty()) return e;
        if ((lo_open ? !(v > lo) : !(v >= lo)) || !(v <= hi))
          return "'" + text + "' is outside " + (lo_open ? "(" : "[") + show(lo) + ", " + show(hi) + "]";
        return std::string();
      },
      "");
}

CLI::Validator port_number() {
  return CLI::Validator(
      [](std::string& text) {
        double v = 0;
        if (std::string e = number_error(text, true, &v); !e.empty()) return e;
        if (!(v >= 1 && v <= 65535))
          return "'" + text + "' is not a port: 1..65535 (0 would bind a port the system picks at random)";
        return std::string();
      },
      "");
}

}  // namespace nomoto::cli
