// Reads an LCM log with LCM's Java log reader and decodes every message on
// nomoto's channels with the Java classes scripts/spy builds: prints
// "CHANNEL decoded N undecodable M" per channel. Exit 1 if any is undecodable.
import java.io.IOException;
import java.util.Map;
import java.util.TreeMap;
import lcm.logging.Log;

public class DecodeLog {
  interface Decoder { void decode(byte[] data) throws IOException; }

  public static void main(String[] args) throws IOException {
    Map<String, Decoder> types = new TreeMap<>();
    types.put("SHIP_STATE", d -> new nomoto.ship_state_t(d));
    types.put("RUDDER_CMD", d -> new nomoto.rudder_cmd_t(d));
    types.put("RUDDER_STATE", d -> new nomoto.rudder_state_t(d));
    types.put("AUTOPILOT_STATUS", d -> new nomoto.autopilot_status_t(d));
    types.put("RECORDER_ACK", d -> new nomoto.recorder_ack_t(d));
    types.put("HEADING_SETPOINT", d -> new nomoto.heading_setpoint_t(d));
    types.put("DISTURBANCE", d -> new nomoto.disturbance_t(d));
    Map<String, int[]> counts = new TreeMap<>();
    Log log = new Log(args[0], "r");
    try {
      while (true) {
        Log.Event ev = log.readNext();
        Decoder dec = types.get(ev.channel);
        if (dec == null) continue;
        int[] c = counts.computeIfAbsent(ev.channel, k -> new int[2]);
        try {
          dec.decode(ev.data);
          c[0]++;
        } catch (IOException e) {
          c[1]++;
        }
      }
    } catch (java.io.EOFException end) {
      // the end of the log
    }
    int bad = 0;
    for (Map.Entry<String, int[]> e : counts.entrySet()) {
      System.out.println(e.getKey() + " decoded " + e.getValue()[0] + " undecodable " + e.getValue()[1]);
      bad += e.getValue()[1];
    }
    System.exit(bad == 0 && !counts.isEmpty() ? 0 : 1);
  }
}
