// Test: lcm-spy's type lookup finds the vcalib jar's types on $CLASSPATH and decodes an LCM log of vcalib replay with them.
//
// Usage: CLASSPATH=vcalib-lcmtypes.jar java -cp lcm.jar LcmSpyTypesSmoke.java LOG CAMERA
// (the source-file launcher of JDK 11+). The vcalib classes are not on -cp: as in lcm-spy, they
// are found by lcm.spy.LCMTypeDatabase, which scans the jars of $CLASSPATH, by fingerprint, and
// decoded through reflection with the class's DataInput constructor, as lcm-spy does.
import java.io.ByteArrayInputStream;
import java.io.DataInputStream;
import java.lang.reflect.Field;
import java.util.ArrayList;
import java.util.List;
import lcm.logging.Log;
import lcm.spy.LCMTypeDatabase;

public class LcmSpyTypesSmoke {
  static int failures = 0;

  static void check(boolean ok, String msg) {
    if (!ok) {
      failures++;
      System.out.println("FAIL: " + msg);
    }
  }

  static Object field(Object msg, String name) throws Exception {
    Field f = msg.getClass().getField(name);
    return f.get(msg);
  }

  public static void main(String[] args) throws Exception {
    String logPath = args[0];
    String camera = args[1];
    String suffix = camera.toUpperCase();
    LCMTypeDatabase db = new LCMTypeDatabase();
    String[][] channels = {
      {"VCALIB_EXTRINSICS_" + suffix, "vcalib.extrinsics_t"},
      {"VCALIB_EXTRINSICS2_" + suffix, "vcalib.extrinsics_v2_t"},
      {"VCALIB_EXTRINSICS3_" + suffix, "vcalib.extrinsics_v3_t"},
    };
    // The types are not on the JVM's class path (-cp): only lcm-spy's $CLASSPATH scan finds them.
    for (String type : new String[] {"vcalib.extrinsics_t", "vcalib.extrinsics_v2_t", "vcalib.extrinsics_v3_t",
                                      "vcalib.status_t"}) {
      try {
        Class.forName(type, true, db.getClass().getClassLoader());
        check(false, type + " is on the JVM's -cp: the test must find it through $CLASSPATH only");
      } catch (ClassNotFoundException expected) {
      }
    }
    List<Object> v1 = new ArrayList<>();
    List<Object> v2 = new ArrayList<>();
    List<Object> v3 = new ArrayList<>();
    Log log = new Log(logPath, "r");
    int events = 0;
    try {
      while (true) {
        Log.Event ev;
        try {
          ev = log.readNext();
        } catch (java.io.EOFException end) {
          break;
        }
        events++;
        long fingerprint = new DataInputStream(new ByteArrayInputStream(ev.data)).readLong();
        Class<?> cls = db.getClassByFingerprint(fingerprint);
        String want = null;
        for (String[] c : channels) {
          if (c[0].equals(ev.channel)) want = c[1];
        }
        check(want != null, "event " + ev.eventNumber + ": unexpected channel " + ev.channel);
        if (cls == null) {
          check(false, "event " + ev.eventNumber + " on " + ev.channel + ": lcm-spy would not know fingerprint "
                + Long.toHexString(fingerprint) + " (is the jar on $CLASSPATH?)");
          continue;
        }
        check(cls.getName().equals(want), "event " + ev.eventNumber + " on " + ev.channel + ": " + cls.getName());
        Object msg = cls.getConstructor(java.io.DataInput.class)
                         .newInstance(new DataInputStream(new ByteArrayInputStream(ev.data)));
        check(camera.equals(field(msg, "camera")), "event " + ev.eventNumber + ": camera " + field(msg, "camera"));
        (cls.getName().endsWith("v3_t") ? v3 : cls.getName().endsWith("v2_t") ? v2 : v1).add(msg);
      }
    } finally {
      log.close();
    }
    check(v1.size() >= 3, v1.size() + " extrinsics_t messages");
    check(v1.size() == v2.size() && v1.size() == v3.size(),
          v1.size() + " extrinsics_t, " + v2.size() + " extrinsics_v2_t, " + v3.size() + " extrinsics_v3_t messages");
    for (int i = 0; i < Math.min(v1.size(), Math.min(v2.size(), v3.size())); i++) {
      for (String f : new String[] {"utime", "status", "yaw_deg", "pitch_deg", "roll_deg", "height_m", "measurements"}) {
        check(field(v1.get(i), f).equals(field(v2.get(i), f)) && field(v1.get(i), f).equals(field(v3.get(i), f)),
              "message " + i + ": extrinsics_t." + f + " " + field(v1.get(i), f) + ", extrinsics_v2_t " + field(v2.get(i), f)
                  + ", extrinsics_v3_t " + field(v3.get(i), f));
      }
      check(field(v2.get(i), "lever_arm_status").equals(field(v3.get(i), "lever_arm_status")),
            "message " + i + ": lever_arm_status differs between v2 and v3");
    }
    if (!v3.isEmpty()) {
      Object last = v3.get(v3.size() - 1);
      System.out.printf("java: %d events, %d extrinsics_t + %d extrinsics_v2_t + %d extrinsics_v3_t; last: status %s yaw %.4f pitch %.4f roll %.4f deg height %.4f m, %s filter%n",
                        events, v1.size(), v2.size(), v3.size(), field(last, "status"), field(last, "yaw_deg"),
                        field(last, "pitch_deg"), field(last, "roll_deg"), field(last, "height_m"), field(last, "filter"));
    }
    System.out.println(failures == 0 ? "OK" : "FAILED: " + failures + " checks");
    System.exit(failures == 0 ? 0 : 1);
  }
}
