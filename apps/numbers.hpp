#pragma once
// One parser for every number on a command line (the nomoto verbs and the
// five processes, and their --config files): a decimal number, finite, not
// empty, no hex, octal, binary, nan or inf, and within the option's range,
// or exit 2 naming the option. A NaN once passed every CLI::Range (a
// comparison with NaN is false): `--publish-hz nan` published 4,500
// states/s, `--max-wait nan` never gave up, and '' was read as 0.
//
//   guard_numbers(app)     every numeric option of app and its subcommands,
//                          before parsing (parse_or_exit and nomoto's main)
//   number_in(lo, hi)      an option's range, on top of it
#include <CLI/CLI.hpp>
#include <string>

namespace nomoto::cli {

/// Why `text` is not a number of the kind (integer or not), or "" when it
/// is one; `value` gets it.
std::string number_error(const std::string& text, bool integer, double* value = nullptr);

/// The numeric parser on every option of `app` (recursively) whose value is
/// a number (CLI11's FLOAT, INT, UINT, NUMBER); idempotent.
void guard_numbers(CLI::App& app);

/// A number within [lo, hi] (lo excluded where `lo_open`), after
/// number_error's checks. The range is said in the error, not in the help.
CLI::Validator number_in(double lo, double hi, bool lo_open = false);

/// A TCP or UDP port to bind or to send to: an integer in 1..65535 (port 0
/// made the system pick a random one).
CLI::Validator port_number();

}  // namespace nomoto::cli
