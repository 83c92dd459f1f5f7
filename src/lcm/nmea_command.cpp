// A heading control system's ROR and HTC in (nmea_command.hpp).
#include "nmea_command.hpp"

#include <fcntl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <stdexcept>

#include "node_util.hpp"
#include "nomoto/io/nmea.hpp"

namespace nomoto::lcm_node {

std::string CommandCounts::describe() const {
  std::ostringstream o;
  o << accepted << " orders taken, " << refused() << " refused (" << bad_sentence << " bad sentences, " << foreign_talker
    << " from a foreign talker, " << empty_field << " with an empty field or a status not A, " << out_of_range
    << " out of range)";
  if (other) o << ", " << other << " other sentences";
  return o.str();
}

NmeaCommandInput::NmeaCommandInput(int port, const std::string& accept_talker, double max_rudder_deg)
    : talker_(accept_talker), talker_named_(!accept_talker.empty()), max_rad_(max_rudder_deg * kRad) {
  if (port < 0) return;
  fd_ = socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_ANY);
  if (fd_ < 0 || bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) < 0)
    throw std::runtime_error("--command-udp " + std::to_string(port) + ": " + std::strerror(errno));
  fcntl(fd_, F_SETFL, O_NONBLOCK);
}

NmeaCommandInput::~NmeaCommandInput() {
  if (fd_ >= 0) close(fd_);
}

void NmeaCommandInput::poll(double now) {
  if (fd_ < 0) return;
  char buf[2048];
  for (;;) {
    const ssize_t n = recv(fd_, buf, sizeof buf, 0);
    if (n <= 0) return;
    std::istringstream in(std::string(buf, static_cast<size_t>(n)));
    for (std::string l; std::getline(in, l);)
      if (l.find_first_not_of(" \r\t") != std::string::npos) line(l, now);
  }
}

double NmeaCommandInput::take_heading() {
  const double h = heading_;
  heading_ = NAN;
  return h;
}

void NmeaCommandInput::refuse(long* counter, const std::string& why) {
  ++*counter;
  if (worth_a_line(static_cast<int>(counts_.refused())))
    std::fprintf(stderr, "nmea: refused a command: %s; %ld refused so far\n", why.c_str(), counts_.refused());
}

void NmeaCommandInput::line(const std::string& text, double now) {
  NmeaSentence s;
  std::string why;
  if (!parse_nmea(text, &s, &why)) return refuse(&counts_.bad_sentence, "'" + text.substr(0, 40) + "': " + why);
  if (s.type != "ROR" && s.type != "HTC") {
    ++counts_.other;
    return;
  }
  if (talker_.empty()) {
    talker_ = s.talker;
    std::fprintf(stderr, "nmea: commands from talker %s (the first heard)\n", talker_.c_str());
  }
  if (s.talker != talker_)
    return refuse(&counts_.foreign_talker, s.talker + s.type + " from talker " + s.talker + " (the authority is " +
                                               talker_ + (talker_named_ ? ", named" : ", the first heard") + ")");
  auto number = [&](size_t k, double* v) {
    if (k >= s.fields.size() || s.fields[k].empty()) return false;
    char* end = nullptr;
    *v = std::strtod(s.fields[k].c_str(), &end);
    return *end == '\0' && std::isfinite(*v);
  };
  double v = 0;
  if (s.type == "ROR") {
    if (!number(0, &v) || s.fields.size() < 2 || s.fields[1] != "A")
      return refuse(&counts_.empty_field, "ROR '" + text + "': no starboard order with status A");
    if (std::abs(v * kRad) > max_rad_ + 1e-12)
      return refuse(&counts_.out_of_range, "ROR " + std::to_string(v) + " deg: beyond the gear's travel");
    rudder_rad_ = v * kRad;
    rudder_at_ = now;
  } else {
    // fields: 1 override, 2-3 rudder, 4 steering mode, 5 turn mode, 6-9 limits, 10 heading to steer,
    // 11 off-track limit, 12 commanded track, 13 heading reference
    const std::string mode = s.fields.size() > 3 ? s.fields[3] : "";
    if (mode != "H" && mode != "S" && mode != "T")
      return refuse(&counts_.out_of_range, "HTC steering mode '" + mode +
                                               "': the bridge takes heading (H, S) and track (T) control; rudder orders come as ROR");
    const size_t k = mode == "T" ? 11 : 9;
    const char* what = mode == "T" ? "no commanded track (field 12)" : "no heading to steer (field 10)";
    if (!number(k, &v)) return refuse(&counts_.empty_field, "HTC '" + text + "': " + what);
    if (!(v >= 0 && v <= 360)) return refuse(&counts_.out_of_range, "HTC heading " + std::to_string(v) + " deg: not in [0, 360]");
    if (s.fields.size() > 12 && !s.fields[12].empty() && s.fields[12] != "T")
      return refuse(&counts_.out_of_range, "HTC heading reference '" + s.fields[12] + "': only true (T); the bridge knows no variation");
    heading_ = v;
    mode_ = mode[0];
  }
  ++counts_.accepted;
}

}  // namespace nomoto::lcm_node
