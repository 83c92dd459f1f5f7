// An operator's course order on HEADING_SETPOINT.
#include <memory>

#include "node_util.hpp"
#include "nomoto/heading_setpoint_t.hpp"

namespace nomoto {
using namespace lcm_node;

struct SetpointSender::Impl {
  lcm::LCM lcm;
  NodeCommon common;
  Stamp stamp;
  explicit Impl(const NodeCommon& c) : lcm(c.lcm_url), common(c) {}
};

SetpointSender::SetpointSender(const NodeCommon& common) : impl_(std::make_unique<Impl>(common)) {}
SetpointSender::~SetpointSender() = default;
bool SetpointSender::good() const { return impl_->lcm.good(); }

void SetpointSender::send(double course_deg) {
  heading_setpoint_t m{};
  impl_->stamp(m);
  m.setpoint = course_deg * kRad;
  impl_->lcm.publish(impl_->common.channels.heading_setpoint, &m);
}

}  // namespace nomoto
