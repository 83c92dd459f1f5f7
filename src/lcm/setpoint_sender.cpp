// An operator's course order on HEADING_SETPOINT.
#include <poll.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>

#include "node_util.hpp"
#include "nomoto/autopilot_status_t.hpp"
#include "nomoto/heading_setpoint_t.hpp"
#include "nomoto/lcm/decode.hpp"

namespace nomoto {
using namespace lcm_node;

struct SetpointSender::Impl {
  lcm::LCM lcm;
  NodeCommon common;
  Stamp stamp;
  long heard = 0;
  int64_t source = 0;
  double setpoint = NAN;  // of the last status [rad]
  std::unique_ptr<SignedLcm> signed_lcm;
  explicit Impl(const NodeCommon& c) : lcm(c.lcm_url), common(c) {
    if (!lcm.good()) return;
    signed_lcm = std::make_unique<SignedLcm>(lcm, c.key, "setpoint");
    lcm_node::subscribe_noted(lcm, common.channels.autopilot_status, &Impl::on_status, this);
  }
  void on_status(const lcm::ReceiveBuffer* rbuf, const std::string&) {
    autopilot_status_t s;
    if (!admit_decoded(lcm, common.channels.autopilot_status, rbuf, &s)) return;
    ++heard;
    source = s.source;
    setpoint = s.setpoint;
  }
  /// Handles messages until pred() or the timeout.
  template <class P>
  bool until(double timeout_s, P pred) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (!pred()) {
      const auto left = std::chrono::duration<double>(end - std::chrono::steady_clock::now()).count();
      if (left <= 0) return false;
      lcm.handleTimeout(std::max(1, static_cast<int>(std::min(left, 0.1) * 1000)));
    }
    return true;
  }
};

SetpointSender::SetpointSender(const NodeCommon& common) : impl_(std::make_unique<Impl>(common)) {}

bool SetpointSender::wait_for_autopilot(double timeout_s) {
  return impl_->until(timeout_s, [&] { return impl_->heard > 0; });
}

bool SetpointSender::confirmed(double course_deg, double timeout_s) {
  const double want = course_deg * kRad;
  const long before = impl_->heard;
  // a status heard after the order, steering it
  return impl_->until(timeout_s, [&] { return impl_->heard > before && std::abs(impl_->setpoint - want) <= 1e-9; });
}

bool SetpointSender::drifted(double course_deg, double seconds, int fd, double* steered_deg) {
  const double want = course_deg * kRad;
  const long before = impl_->heard;
  bool off = false;
  const double end = mono_s() + seconds;
  while (!off && !stop_requested()) {
    const double left = end - mono_s();
    if (left <= 0) break;
    if (fd >= 0) {  // the operator's input or the autopilot's status, whichever comes first
      pollfd p[2] = {{fd, POLLIN, 0}, {impl_->lcm.getFileno(), POLLIN, 0}};
      if (::poll(p, 2, static_cast<int>(std::min(left, 0.1) * 1000) + 1) > 0) {
        if (p[1].revents & POLLIN) impl_->lcm.handle();
        if (p[0].revents & (POLLIN | POLLHUP)) return false;
      }
    } else {
      impl_->lcm.handleTimeout(static_cast<int>(std::min(left, 0.1) * 1000) + 1);
    }
    off = impl_->heard > before && std::abs(impl_->setpoint - want) > 1e-9;
  }
  if (off && steered_deg) *steered_deg = impl_->setpoint / kRad;
  return off;
}

long SetpointSender::statuses_heard() const { return impl_->heard; }
int64_t SetpointSender::last_status_source() const { return impl_->source; }
SetpointSender::~SetpointSender() = default;
bool SetpointSender::good() const { return impl_->lcm.good(); }

void SetpointSender::send(double course_deg) {
  heading_setpoint_t m{};
  impl_->stamp(m);
  m.setpoint = course_deg * kRad;
  lcm_node::publish(impl_->lcm, impl_->common.channels.heading_setpoint, m);
}

}  // namespace nomoto
