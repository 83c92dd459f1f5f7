#pragma once
// Where the NMEA bridge's sentences go (private to src/lcm/): UDP datagrams
// (unicast or broadcast), TCP clients of a server, a serial line or a
// pseudo-terminal. In lockstep a line is written blocking, every sentence at
// the line's pace; in realtime a sentence the line cannot take is dropped
// and counted.
#include <netinet/in.h>
#include <termios.h>

#include <string>
#include <vector>

#include "nomoto/lcm/nodes.hpp"

namespace nomoto::lcm_node {

/// The termios speed of a baud rate (B0: not one the bridge offers).
speed_t baud_flag(int baud);

/// Where the sentences go.
class Wire {
 public:
  explicit Wire(const NmeaNodeOptions& o);
  ~Wire();
  /// Bytes written and not yet taken by the line's reader: a pty's slave's
  /// input queue (the bridge holds the slave open: a reader may come, go
  /// and come back without hanging the line up), a serial line's output queue.
  int pending_output() const;
  void send(const std::string& sentence);
  void accept_clients();
  long bytes() const { return bytes_; }
  long send_errors() const { return send_errors_; }
  long dropped() const { return dropped_; }
  std::string pty_path;

 private:
  void open_udp(const std::string& target, bool broadcast);
  void open_tcp(int port);
  void open_pty(int baud);
  void open_serial(const std::string& dev, int baud);
  bool blocking_;
  std::vector<int> udp_;
  std::vector<sockaddr_in> udp_to_;
  int listen_ = -1, line_ = -1, slave_ = -1;
  std::vector<int> clients_;
  long bytes_ = 0, send_errors_ = 0, dropped_ = 0;
};

}  // namespace nomoto::lcm_node
