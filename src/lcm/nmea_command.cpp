// A heading control system's ROR and HTC in (nmea_command.hpp).
#include "nmea_command.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <numeric>
#include <sstream>
#include <stdexcept>

#include "nmea_order.hpp"
#include "node_util.hpp"
#include "nomoto/core/format.hpp"

namespace nomoto::lcm_node {

std::string CommandCounts::describe() const {
  std::ostringstream o;
  o << accepted << " orders taken, " << refused() << " refused (" << bad_sentence << " bad sentences, " << bad_number
    << " with a field not a plain number, " << foreign_talker << " from a foreign talker, " << empty_field
    << " with an empty field or a status not A, " << out_of_range << " out of range or beyond HTC's limits, " << over_rate
    << " above the rate), " << foreign_peer << " datagrams from peers not allowed dropped";
  if (other) o << ", " << other << " other sentences";
  return o.str();
}

NmeaCommandInput::NmeaCommandInput(const CommandRules& rules)
    : rules_(rules), talker_(rules.talker), talker_named_(!rules.talker.empty()) {}

double NmeaCommandInput::rudder_rad() const {
  const double lim = std::isfinite(rudder_limit_deg_) ? std::min(rudder_limit_deg_, rules_.max_rudder_deg) : rules_.max_rudder_deg;
  return std::clamp(rudder_deg_, -lim, lim) * kRad;
}

double NmeaCommandInput::take_heading() {
  const bool fresh = heading_new_;
  heading_new_ = false;
  return fresh ? heading_ : NAN;
}

void NmeaCommandInput::refuse(long* counter, const std::string& why) {
  ++*counter;
  if (worth_a_line(static_cast<int>(counts_.refused())))
    std::fprintf(stderr, "nmea: refused a command: %s; %ld refused so far\n", why.c_str(), counts_.refused());
}

long NmeaCommandInput::orders_in_window(double now) {
  const long b = static_cast<long>(std::floor(now * 10));
  if (bin_ < 0 || b - bin_ >= 10) bins_.fill(0);
  else
    for (long k = bin_ + 1; k <= b; ++k) bins_[static_cast<size_t>(k % 10)] = 0;
  if (b > bin_) bin_ = b;
  while (!heading_history_.empty() && heading_history_.front().first < now - 1.0) {
    heading_settled_ = heading_history_.front().second;
    heading_history_.pop_front();
  }
  return std::accumulate(bins_.begin(), bins_.end(), 0L);
}

bool NmeaCommandInput::over_rate(double now) {
  if (over_ && orders_in_window(now) <= rules_.max_orders_hz) over_ = false;
  return over_;
}

void NmeaCommandInput::start_over_rate(double now) {
  over_ = true;
  rudder_deg_ = NAN, rudder_at_ = NAN;  // the order in force came in the burst, or is stale by now
  if (!heading_history_.empty()) {  // the heading the burst changed: back to the one before it
    heading_ = heading_settled_;
    heading_new_ = std::isfinite(heading_);
    heading_history_.clear();
  }
  std::fprintf(stderr, "nmea: more than %s orders in a second from talker %s (at %.1f s): every order refused until "
                       "the rate falls, no rudder order in force (midships) (alarm)\n",
               fmt(rules_.max_orders_hz).c_str(), talker_.c_str(), now);
}

void NmeaCommandInput::line(const std::string& text, double now) {
  const DecodedOrder d = decode_order(text, rules_.max_rudder_deg);
  if (d.refusal == OrderRefusal::kBadSentence) return refuse(&counts_.bad_sentence, d.why);
  if (d.refusal == OrderRefusal::kNotAnOrder) {
    ++counts_.other;
    return;
  }
  if (talker_.empty()) {
    talker_ = d.talker;
    std::fprintf(stderr, "nmea: commands from talker %s (the first heard)\n", talker_.c_str());
  }
  if (d.talker != talker_)
    return refuse(&counts_.foreign_talker, d.talker + d.type + " from talker " + d.talker + " (the authority is " +
                                               talker_ + (talker_named_ ? ", named" : ", the first heard") + ")");
  // the rate: every order of the talker counts, taken or not
  const long n = orders_in_window(now) + 1;
  ++bins_[static_cast<size_t>(bin_ % 10)];
  if (n > rules_.max_orders_hz) {
    if (!over_) start_over_rate(now);
    return refuse(&counts_.over_rate, d.type + ": " + std::to_string(n) + " orders in the last second, above --max-order-hz " +
                                          fmt(rules_.max_orders_hz));
  }
  switch (d.refusal) {
    case OrderRefusal::kBadNumber: return refuse(&counts_.bad_number, d.why);
    case OrderRefusal::kEmptyField: return refuse(&counts_.empty_field, d.why);
    case OrderRefusal::kOutOfRange: return refuse(&counts_.out_of_range, d.why);
    default: break;
  }
  if (d.type == "ROR") {
    if (std::isfinite(rudder_limit_deg_) && std::abs(d.rudder_deg) > rudder_limit_deg_ + 1e-9)
      return refuse(&counts_.out_of_range, "ROR " + fmt(d.rudder_deg) + " deg: beyond HTC's rudder limit (" + fmt(rudder_limit_deg_) + " deg)");
    rudder_deg_ = d.rudder_deg;
    rudder_at_ = now;
  } else {
    if (!(heading_ == d.heading_deg)) {  // a change: kept for a second, in case it came in a burst
      if (heading_history_.empty()) heading_settled_ = heading_;
      heading_history_.emplace_back(now, d.heading_deg);
    }
    heading_ = d.heading_deg;
    heading_new_ = true;
    mode_ = d.mode;
    rudder_limit_deg_ = d.rudder_limit_deg, off_heading_deg_ = d.off_heading_deg, rate_of_turn_dpm_ = d.rate_of_turn_dpm;
  }
  ++counts_.accepted;
}

bool parse_peer(const std::string& text, in_addr* addr, int* port) {
  const auto colon = text.find(':');
  const std::string host = text.substr(0, colon);
  *port = 0;
  if (colon != std::string::npos) {
    const std::string p = text.substr(colon + 1);
    if (p.empty() || p.size() > 5 || p.find_first_not_of("0123456789") != std::string::npos) return false;
    *port = std::atoi(p.c_str());
    if (*port < 1 || *port > 65535) return false;
  }
  return inet_pton(AF_INET, host.c_str(), addr) == 1;
}

CommandPort::CommandPort(int port, const std::string& bind_addr, const std::vector<std::string>& allow) {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<uint16_t>(port));
  if (inet_pton(AF_INET, bind_addr.c_str(), &a.sin_addr) != 1)
    throw std::invalid_argument("--command-bind " + bind_addr + ": not an IPv4 address");
  for (const auto& p : allow) {
    in_addr x{};
    int pp = 0;
    if (!parse_peer(p, &x, &pp)) throw std::invalid_argument("--allow-peer " + p + ": expected an IPv4 ADDR or ADDR:PORT");
    allow_.emplace_back(x, pp);
  }
  fd_ = socket(AF_INET, SOCK_DGRAM, 0);
  if (fd_ < 0 || bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) < 0)
    throw std::runtime_error("--command-udp " + std::to_string(port) + " --command-bind " + bind_addr + ": " + std::strerror(errno));
  fcntl(fd_, F_SETFL, O_NONBLOCK);
  where_ = "UDP " + bind_addr + ":" + std::to_string(port) + ", ";
  if (allow.empty()) where_ += "from every peer that reaches it (no --allow-peer)";
  else {
    where_ += "from";
    for (const auto& p : allow) where_ += " " + p;
    where_ += " only";
  }
}

CommandPort::~CommandPort() {
  if (fd_ >= 0) close(fd_);
}

std::string CommandPort::describe() const { return where_; }

int CommandPort::port() const {
  sockaddr_in a{};
  socklen_t len = sizeof a;
  return getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &len) == 0 ? ntohs(a.sin_port) : -1;
}

void CommandPort::poll(NmeaCommandInput& in, double now) {
  char buf[2048];
  for (;;) {
    sockaddr_in from{};
    socklen_t len = sizeof from;
    const ssize_t n = recvfrom(fd_, buf, sizeof buf, 0, reinterpret_cast<sockaddr*>(&from), &len);
    if (n < 0) return;
    const int from_port = ntohs(from.sin_port);
    const bool allowed = allow_.empty() || std::any_of(allow_.begin(), allow_.end(), [&](const auto& p) {
                           return p.first.s_addr == from.sin_addr.s_addr && (p.second == 0 || p.second == from_port);
                         });
    if (!allowed) {
      const long k = ++in.counts().foreign_peer;
      if (worth_a_line(static_cast<int>(std::min<long>(k, 1 << 30)))) {
        char ip[INET_ADDRSTRLEN] = "?";
        inet_ntop(AF_INET, &from.sin_addr, ip, sizeof ip);
        std::fprintf(stderr, "nmea: dropped a datagram from %s:%d: not an allowed peer (--allow-peer); %ld dropped so far\n", ip,
                     from_port, k);
      }
      continue;
    }
    std::istringstream lines(std::string(buf, static_cast<size_t>(n)));
    for (std::string l; std::getline(lines, l);)
      if (l.find_first_not_of(" \r\t") != std::string::npos) in.line(l, now);
  }
}

}  // namespace nomoto::lcm_node
