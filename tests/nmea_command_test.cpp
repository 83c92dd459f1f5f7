// The NMEA bridge's command input (src/lcm/nmea_command.hpp), fed lines
// directly: ROR within the gear's travel, HTC by its steering mode (heading
// control takes field 10, track control field 12), and what is refused and
// counted by reason.
#include <gtest/gtest.h>

#include <cmath>

#include "../src/lcm/nmea_command.hpp"
#include "nomoto/io/nmea.hpp"

using namespace nomoto;
using namespace nomoto::lcm_node;

TEST(NmeaCommand, TrackControlSteersTheCommandedTrackAndHeadingControlTheHeadingToSteer) {
  NmeaCommandInput in(-1, "AG", 35.0);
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
  NmeaCommandInput in(-1, "AG", 35.0);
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
  NmeaCommandInput in(-1, "AG", 35.0);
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
