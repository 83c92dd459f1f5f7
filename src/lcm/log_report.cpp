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
  if (ticks_missing)
    lost += "; " + std::to_string(ticks_missing) + " ticks missing from the verified stream, the first tick " +
            std::to_string(first_missing_tick) + " (a message damaged or lost: its signature failed or it is absent)";
  if (commands_lost)
    lost += "; " + std::to_string(commands_lost) + " of the autopilot's commands missing from the verified stream, " +
            "the first after tick " + std::to_string(commands_lost_after_tick) + " (its sequence numbers jump)";
  if (!runs_broken.empty()) lost += "; " + runs_broken;
  o += lost;
  if (realtime_lost)
    o += "; " + std::to_string(realtime_lost) +
         " loop messages missing from the verified stream (lost by the recording, or damaged) where no tick lacks "
         "its message: a realtime run's, or a lockstep command answered again";
  std::string dropped;
  if (unverified) dropped += " " + std::to_string(unverified) + " not signed with the key";
  if (replays)
    dropped += " " + std::to_string(replays) + " copies of signed messages already read (replays; the first at tick " +
               std::to_string(first_replay_tick) + ")";
  if (foreign) dropped += " " + std::to_string(foreign) + " from other sources";
  if (invalid) dropped += " " + std::to_string(invalid) + " invalid";
  if (repeats) dropped += " " + std::to_string(repeats) + " repeats";
  if (out_of_order) dropped += " " + std::to_string(out_of_order) + " out of order in time";
  std::string missing;
  if (commands_missing)
    missing += "; " + std::to_string(commands_missing) + " ticks without the command answering them (rudder_cmd_deg left empty)";
  if (disturbance_missing)
    missing += "; DISTURBANCE missing for " + std::to_string(disturbance_missing) + " ticks: its columns left out";
  if (dropped.empty() && missing.empty()) return o + (lost.empty() ? "; nothing dropped" : "; nothing else dropped");
  if (!dropped.empty()) o += "; dropped:" + dropped;
  return o + missing;
}

std::string LogReadReport::signatures() const {
  if (key_given)
    return verified == 0 ? "no message is signed with the key"
                         : "signed: " + std::to_string(verified) + " loop messages verified with the key" +
                               (unverified ? ", " + std::to_string(unverified) + " others dropped (unsigned or not the key's)"
                                           : std::string());
  if (signed_unchecked)
    return "a signed recording read without --key: its signatures are not verified (a rogue's messages would be read "
           "as the loop's)";
  return "an unsigned recording: nothing in it proves which process wrote it (a signed loop: nomoto keygen, --key)";
}

}  // namespace nomoto
