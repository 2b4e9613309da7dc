// lcm-spy's view without the window: decodes every message on the bus the
// way lcm.spy.Spy does (lcm.spy.LCMTypeDatabase over the class path, then the
// type's DataInput constructor) and prints, after the given seconds, one line
// per channel: "channel<TAB>type<TAB>count<TAB>undecodable".
// Run by `scripts/lcm-spy --check SECONDS`.

import java.io.DataInputStream;
import java.io.IOException;
import java.lang.reflect.Constructor;
import java.util.Map;
import java.util.TreeMap;
import lcm.lcm.LCM;
import lcm.lcm.LCMDataInputStream;
import lcm.lcm.LCMSubscriber;
import lcm.spy.LCMTypeDatabase;

public class SpyCheck implements LCMSubscriber {
    static class Row { String type = "?"; long count; long undecodable; }

    private final LCMTypeDatabase db = new LCMTypeDatabase();
    private final Map<String, Row> rows = new TreeMap<>();

    public synchronized void messageReceived(LCM lcm, String channel, LCMDataInputStream ins) {
        Row row = rows.computeIfAbsent(channel, c -> new Row());
        row.count++;
        try {
            byte[] data = ins.getBuffer();
            int offset = ins.getBufferOffset();
            long fingerprint = 0;
            for (int i = 0; i < 8; i++) fingerprint = (fingerprint << 8) | (data[offset + i] & 0xff);
            Class<?> cls = db.getClassByFingerprint(fingerprint);
            if (cls == null) { row.undecodable++; return; }
            Constructor<?> ctor = cls.getConstructor(java.io.DataInput.class);
            ctor.newInstance(new DataInputStream(new java.io.ByteArrayInputStream(data, offset, data.length - offset)));
            row.type = cls.getName();
        } catch (Exception e) {
            row.undecodable++;
        }
    }

    public static void main(String[] args) throws IOException, InterruptedException {
        if (args.length < 1) { System.err.println("usage: SpyCheck SECONDS [LCM_URL]"); System.exit(2); }
        double seconds = Double.parseDouble(args[0]);
        LCM lcm = args.length > 1 ? new LCM(args[1]) : new LCM();
        SpyCheck check = new SpyCheck();
        lcm.subscribeAll(check);
        Thread.sleep((long) (seconds * 1000));
        synchronized (check) {
            for (Map.Entry<String, Row> e : check.rows.entrySet()) {
                Row r = e.getValue();
                System.out.println(e.getKey() + "\t" + r.type + "\t" + r.count + "\t" + r.undecodable);
            }
        }
        System.out.flush();
        System.exit(0);
    }
}
