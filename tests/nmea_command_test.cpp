// The NMEA bridge's command input (src/lcm/nmea_command.hpp) and its pure
// decoder (nmea_order.hpp), fed lines directly: ROR within the gear's
// travel, HTC by its steering mode (heading control takes field 10, track
// control field 12) and its limits, strict numbers, the rate limit, and
// what is refused and counted by reason.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <thread>

#include "../src/lcm/nmea_authority.hpp"
#include "../src/lcm/nmea_command.hpp"
#include "../src/lcm/nmea_order.hpp"
#include "nomoto/io/nmea.hpp"

using namespace nomoto;
using namespace nomoto::lcm_node;

TEST(NmeaCommand, TrackControlSteersTheCommandedTrackAndHeadingControlTheHeadingToSteer) {
  NmeaCommandInput in(CommandRules{"AG", 35.0, 20.0});
  in.line(nmea_sentence("AGHTC,V,,,H,N,,,,,123.4,,,T"), 0.0);
  EXPECT_DOUBLE_EQ(in.take_heading(), 123.4);
  EXPECT_EQ(in.mode(), 'H');
  EXPECT_TRUE(std::isnan(in.take_heading()));  // taken once
  // track control: the commanded track (field 12), the heading to steer empty.
  // The code before this test read field 10 whatever the mode, and refused this.
  in.line(nmea_sentence("AGHTC,V,,,T,N,,,,,,0.1,45.0,T"), 1.0);
  EXPECT_DOUBLE_EQ(in.take_heading(), 45.0);
  EXPECT_EQ(in.mode(), 'T');
  EXPECT_EQ(in.counts().accepted, 2);
  EXPECT_EQ(in.counts().refused(), 0);
}

TEST(NmeaCommand, RudderControlManualModeAndAMagneticReferenceAreRefused) {
  NmeaCommandInput in(CommandRules{"AG", 35.0, 20.0});
  // R (rudder control) with a heading in field 10: the code before read it as a heading to steer
  in.line(nmea_sentence("AGHTC,V,10.0,R,R,N,,,,,200.0,,,T"), 0.0);
  in.line(nmea_sentence("AGHTC,V,,,M,N,,,,,200.0,,,T"), 0.0);
  in.line(nmea_sentence("AGHTC,V,,,H,N,,,,,200.0,,,M"), 0.0);  // magnetic: no variation known
  in.line(nmea_sentence("AGHTC,V,,,H,N,,,,,400.0,,,T"), 0.0);
  in.line(nmea_sentence("AGHTC,V,,,T,N,,,,,200.0,,,T"), 0.0);  // track control without a track
  EXPECT_TRUE(std::isnan(in.take_heading()));
  EXPECT_EQ(in.counts().out_of_range, 4);
  EXPECT_EQ(in.counts().empty_field, 1);
  EXPECT_EQ(in.counts().accepted, 0);
}

TEST(NmeaCommand, RudderOrdersWithinTheGearsTravelFromTheNamedTalker) {
  NmeaCommandInput in(CommandRules{"AG", 35.0, 20.0});
  in.line(nmea_sentence("AGROR,-12.5,A,,,B"), 2.0);
  EXPECT_NEAR(in.rudder_rad(), -12.5 * M_PI / 180, 1e-15);
  EXPECT_DOUBLE_EQ(in.rudder_at(), 2.0);
  in.line(nmea_sentence("AGROR,36.0,A,,,B"), 3.0);  // beyond 35 deg
  in.line(nmea_sentence("AGROR,5.0,V,,,B"), 3.0);   // status not A
  in.line(nmea_sentence("IIROR,5.0,A,,,B"), 3.0);   // a second talker
  in.line("$AGROR,5.0,A,,,B*00", 3.0);              // a wrong checksum
  EXPECT_NEAR(in.rudder_rad(), -12.5 * M_PI / 180, 1e-15);  // none used
  EXPECT_DOUBLE_EQ(in.rudder_at(), 2.0);
  EXPECT_EQ(in.counts().out_of_range, 1);
  EXPECT_EQ(in.counts().empty_field, 1);
  EXPECT_EQ(in.counts().foreign_talker, 1);
  EXPECT_EQ(in.counts().bad_sentence, 1);
}

TEST(NmeaOrder, NumbersArePlainDecimalsOnly) {
  double v = 0;
  for (const char* ok : {"35", "35.0", "-12.5", "+3", "0.5", ".5", "35."}) EXPECT_TRUE(strict_decimal(ok, &v)) << ok;
  EXPECT_TRUE(strict_decimal("-12.5", &v));
  EXPECT_DOUBLE_EQ(v, -12.5);
  // strtod takes every one of these; the field is refused whole
  for (const char* bad : {"0x23", "3.5e1", "35e0", " 35", "35 ", "inf", "nan", "INF", "-", ".", "", "1.2.3", "35,0",
                          "0x1p5", "12345678901234567"})
    EXPECT_FALSE(strict_decimal(bad, &v)) << "'" << bad << "'";
  // in a sentence: refused as a bad number, naming the field; never read in part
  const DecodedOrder hex = decode_order(nmea_sentence("AGROR,0x23,A,,V"), 35);
  EXPECT_EQ(hex.refusal, OrderRefusal::kBadNumber);
  EXPECT_NE(hex.why.find("ROR field 1 (starboard rudder order) '0x23'"), std::string::npos) << hex.why;
  EXPECT_EQ(decode_order(nmea_sentence("AGROR,3.5e1,A,,V"), 35).refusal, OrderRefusal::kBadNumber);
  EXPECT_EQ(decode_order(nmea_sentence("AGHTC,V,,,H,N,,,,,1e2,,,T"), 35).refusal, OrderRefusal::kBadNumber);
  // a limit field that is not a number spoils the HTC
  const DecodedOrder lim = decode_order(nmea_sentence("AGHTC,V,,,H,N,0x0A,,,,100.0,,,T"), 35);
  EXPECT_EQ(lim.refusal, OrderRefusal::kBadNumber);
  EXPECT_NE(lim.why.find("field 6 (rudder limit)"), std::string::npos) << lim.why;
  const DecodedOrder good = decode_order(nmea_sentence("AGROR,-35.0,A,,V"), 35);
  ASSERT_TRUE(good.ok()) << good.why;
  EXPECT_DOUBLE_EQ(good.rudder_deg, -35.0);
}

TEST(NmeaOrder, HtcLimitsAreReadWhereGiven) {
  // IEC 61162-1 HTC: 6 rudder limit, 7 off-heading limit, 9 rate of turn [deg/min]
  const DecodedOrder d = decode_order(nmea_sentence("AGHTC,V,,,H,T,10.0,5.0,,30.0,90.0,,,T"), 35);
  ASSERT_TRUE(d.ok()) << d.why;
  EXPECT_DOUBLE_EQ(d.rudder_limit_deg, 10.0);
  EXPECT_DOUBLE_EQ(d.off_heading_deg, 5.0);
  EXPECT_DOUBLE_EQ(d.rate_of_turn_dpm, 30.0);
  EXPECT_DOUBLE_EQ(d.heading_deg, 90.0);
  const DecodedOrder none = decode_order(nmea_sentence("AGHTC,V,,,H,N,,,,,90.0,,,T"), 35);
  ASSERT_TRUE(none.ok());
  EXPECT_TRUE(std::isnan(none.rudder_limit_deg) && std::isnan(none.off_heading_deg) && std::isnan(none.rate_of_turn_dpm));
  EXPECT_EQ(decode_order(nmea_sentence("AGHTC,V,,,H,T,,,,0,90.0,,,T"), 35).refusal, OrderRefusal::kOutOfRange);
  EXPECT_EQ(decode_order(nmea_sentence("AGHTC,V,,,H,T,,-5,,,90.0,,,T"), 35).refusal, OrderRefusal::kOutOfRange);
  // the setpoint turns the short way at the step
  EXPECT_DOUBLE_EQ(heading_toward(350, 10, 5), 355);
  EXPECT_DOUBLE_EQ(heading_toward(355, 10, 30), 10);
  EXPECT_DOUBLE_EQ(heading_toward(10, 350, 5), 5);
  EXPECT_DOUBLE_EQ(heading_toward(2, 350, 5), 357);
}

TEST(NmeaCommand, HtcsRudderLimitBoundsTheOrdersTaken) {
  NmeaCommandInput in(CommandRules{"AG", 35.0, 20.0});
  in.line(nmea_sentence("AGROR,30.0,A,,V"), 0.0);
  EXPECT_NEAR(in.rudder_rad(), 30 * M_PI / 180, 1e-12);
  in.line(nmea_sentence("AGHTC,V,,,H,N,10.0,,,,20.0,,,T"), 0.05);  // rudder limit 10 deg
  EXPECT_NEAR(in.rudder_rad(), 10 * M_PI / 180, 1e-12);  // the order in force held within it
  in.line(nmea_sentence("AGROR,-15.0,A,,V"), 0.1);
  EXPECT_EQ(in.counts().out_of_range, 1);
  in.line(nmea_sentence("AGROR,-8.0,A,,V"), 0.15);
  EXPECT_NEAR(in.rudder_rad(), -8 * M_PI / 180, 1e-12);
  in.line(nmea_sentence("AGHTC,V,,,H,N,,,,,20.0,,,T"), 0.2);  // no limit given: the gear's travel again
  in.line(nmea_sentence("AGROR,-15.0,A,,V"), 0.25);
  EXPECT_NEAR(in.rudder_rad(), -15 * M_PI / 180, 1e-12);
}

TEST(NmeaCommand, OrdersAboveTheRateAreRefusedAndTheBurstIsUndone) {
  // a controller at 10 Hz holding 20 deg, then a burst: 0/180 deg HTCs and hard-over RORs at 200 Hz
  NmeaCommandInput in(CommandRules{"AG", 35.0, 20.0});
  double t = 0;
  in.line(nmea_sentence("AGHTC,V,,,H,N,,,,,20.0,,,T"), t);
  EXPECT_DOUBLE_EQ(in.take_heading(), 20.0);
  for (int i = 0; i < 30; ++i, t += 0.1) in.line(nmea_sentence("AGROR,2.0,A,,V"), t);
  EXPECT_FALSE(in.over_rate(t));
  const long taken = in.counts().accepted;
  for (int i = 0; i < 400; ++i, t += 0.005)
    in.line(nmea_sentence(i % 2 ? "AGROR,35.0,A,,V" : (i % 4 ? "AGHTC,V,,,H,N,,,,,180.0,,,T" : "AGHTC,V,,,H,N,,,,,0.0,,,T")), t);
  EXPECT_TRUE(in.over_rate(t));
  EXPECT_LE(in.counts().accepted - taken, 20);  // at most the rate's worth before the alarm
  EXPECT_GE(in.counts().over_rate, 380);
  EXPECT_TRUE(std::isnan(in.rudder_at()));  // no rudder order in force: midships
  EXPECT_DOUBLE_EQ(in.take_heading(), 20.0);  // the heading to steer before the burst
  in.line(nmea_sentence("AGROR,2.0,A,,V"), t + 0.5);  // still within the second of the burst
  EXPECT_TRUE(std::isnan(in.rudder_at()));
  EXPECT_FALSE(in.over_rate(t + 1.1));
  in.line(nmea_sentence("AGROR,3.0,A,,V"), t + 1.2);
  EXPECT_NEAR(in.rudder_rad(), 3 * M_PI / 180, 1e-12);
  // another talker's flood does not count against the authority's rate
  NmeaCommandInput b(CommandRules{"AG", 35.0, 20.0});
  for (int i = 0; i < 400; ++i) b.line(nmea_sentence("IIROR,35.0,A,,V"), i * 0.005);
  b.line(nmea_sentence("AGROR,1.0,A,,V"), 2.0);
  EXPECT_FALSE(b.over_rate(2.0));
  EXPECT_EQ(b.counts().foreign_talker, 400);
  EXPECT_EQ(b.counts().accepted, 1);
}

namespace {
/// Sends `body` as one sentence to 127.0.0.1:port.
void send_to(int port, const std::string& body) {
  const int fd = socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  const std::string d = nmea_sentence(body) + "\r\n";
  sendto(fd, d.data(), d.size(), 0, reinterpret_cast<sockaddr*>(&a), sizeof a);
  close(fd);
}
/// Polls until `n` orders are taken (or 5 s).
bool taken(CommandAuthority& auth, long n) {
  for (int i = 0; i < 500 && auth.input().counts().accepted < n; ++i) {
    auth.poll();
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return auth.input().counts().accepted >= n;
}
}  // namespace

TEST(NmeaAuthority, HtcsRateOfTurnPacesTheSetpointAndItsOffHeadingLimitRaisesAnAlarm) {
  // LCM in memory; the command port on loopback, a port of the system's choosing
  lcm::LCM lcm("memq://");
  ASSERT_TRUE(lcm.good());
  NmeaNodeOptions o;
  o.command_port = 0;
  o.accept_talker = "AG";
  CommandAuthority auth(o, lcm);
  ASSERT_GT(auth.port(), 0);
  // heading to steer 30 deg at 60 deg/min (1 deg/s), off-heading limit 5 deg; the ship holds 20
  send_to(auth.port(), "AGHTC,V,,,H,T,,5.0,,60.0,30.0,,,T");
  ASSERT_TRUE(taken(auth, 1));
  ship_state_t m{};
  m.heading = 20 * M_PI / 180;
  std::vector<double> htd;
  long alarm_at = -1;
  for (int k = 0; k <= 150; ++k) {
    m.seq = k, m.t_sim = 0.1 * k;
    std::vector<std::string> out;
    auth.answer(m, &out);
    for (const auto& s : out) {
      NmeaSentence p;
      std::string why;
      ASSERT_TRUE(parse_nmea(s, &p, &why)) << s;
      if (p.type == "HTD") htd.push_back(std::stod(p.fields[9]));
      if (p.type == "ALR" && p.fields[1] == "002" && p.fields[2] == "A" && alarm_at < 0) alarm_at = k;
    }
  }
  ASSERT_EQ(htd.size(), 151u);
  EXPECT_DOUBLE_EQ(htd[0], 20.0);   // from the ship's heading
  EXPECT_NEAR(htd[10], 21.0, 0.05);  // 1 deg/s of ship time
  EXPECT_NEAR(htd[50], 25.0, 0.05);
  EXPECT_DOUBLE_EQ(htd[150], 30.0);
  EXPECT_GE(alarm_at, 50);  // off heading once the setpoint is 5 deg beyond the ship's 20
  EXPECT_LE(alarm_at, 52);
  // a rudder limit of 10 deg: 15 refused, 8 taken and commanded
  send_to(auth.port(), "AGHTC,V,,,H,N,10.0,,,,20.0,,,T");
  send_to(auth.port(), "AGROR,15.0,A,,V");
  send_to(auth.port(), "AGROR,8.0,A,,V");
  ASSERT_TRUE(taken(auth, 3));
  EXPECT_EQ(auth.input().counts().out_of_range, 1);
  EXPECT_NEAR(auth.input().rudder_rad(), 8 * M_PI / 180, 1e-12);
}
