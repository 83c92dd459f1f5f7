// What a log is and what reading it kept (nomoto/lcm/log.hpp): the LCM log's
// sync word, and the reader's report in words.
#include <fstream>
#include <string>

#include "nomoto/lcm/log.hpp"

namespace nomoto {

bool is_lcm_log(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  unsigned char magic[4] = {0, 0, 0, 0};
  in.read(reinterpret_cast<char*>(magic), 4);
  // LCM log events start with the sync word 0xEDA1DA01 (big-endian)
  return in.gcount() == 4 && magic[0] == 0xED && magic[1] == 0xA1 && magic[2] == 0xDA && magic[3] == 0x01;
}

std::string LogReadReport::summary() const {
  std::string o = runs > 1 ? std::to_string(kept) + " ticks in " + std::to_string(runs) + " runs of the ship"
                           : std::to_string(kept) + " ticks of ship source " + std::to_string(ship_source);
  std::string lost;  // what the file itself lost: said first, never "nothing dropped"
  if (events_missing)
    lost += "; " + std::to_string(events_missing) +
            " log events missing (their event numbers jump: damaged bytes the reader skipped)";
  if (events_back)
    lost += "; " + std::to_string(events_back) +
            " log events out of their place (their event numbers go back: a block of the file repeated or moved)";
  if (bytes_skipped)
    lost += "; " + std::to_string(bytes_skipped) + " damaged bytes skipped (no whole event in them)";
  if (read_to_byte < file_bytes)
    lost += "; the reader stopped at byte " + std::to_string(read_to_byte) + " of " + std::to_string(file_bytes) +
            " (a cut or damaged file: the rest is not read)";
  if (end_missing) lost += "; the last run has no END tick (the recording stops before the ship's end)";
  if (damage_after_tick != kNoDamage)
    lost += damage_after_tick >= 0 ? "; the first damage follows tick " + std::to_string(damage_after_tick)
                                   : std::string("; the damage comes before the first tick");
  o += lost;
  if (foreign + invalid + repeats + out_of_order + disturbance_missing + commands_missing == 0)
    return o + (lost.empty() ? "; nothing dropped" : "; nothing else dropped");
  if (foreign + invalid + repeats + out_of_order) o += "; dropped:";
  if (foreign) o += " " + std::to_string(foreign) + " from other sources";
  if (invalid) o += " " + std::to_string(invalid) + " invalid";
  if (repeats) o += " " + std::to_string(repeats) + " repeats";
  if (out_of_order) o += " " + std::to_string(out_of_order) + " out of order in time";
  if (commands_missing)
    o += "; " + std::to_string(commands_missing) + " ticks without the command answering them (rudder_cmd_deg left empty)";
  if (disturbance_missing)
    o += "; DISTURBANCE missing for " + std::to_string(disturbance_missing) + " ticks: its columns left out";
  return o;
}

}  // namespace nomoto
