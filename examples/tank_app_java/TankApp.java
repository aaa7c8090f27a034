// A Tank app written as an integrator would: only the lcm-gen bindings of lcmtypes/ and the
// wire protocol in docs/protocol.md, no mrtm code. It asks Tank's MRTM for an office, books
// an escort there and cancels it, and handles a person the directory does not know.
//
//   java -cp CLASSES:lcm.jar TankApp [--lcm-url URL] [--caller ID] [--person NAME]
//                                    [--unknown NAME]
import java.io.ByteArrayOutputStream;
import java.io.DataOutputStream;
import java.io.IOException;
import java.nio.ByteBuffer;
import java.nio.charset.StandardCharsets;
import java.security.MessageDigest;
import java.security.NoSuchAlgorithmException;
import java.security.SecureRandom;
import java.time.Instant;
import java.time.temporal.ChronoUnit;
import java.util.Map;
import java.util.concurrent.BlockingQueue;
import java.util.concurrent.ConcurrentHashMap;
import java.util.concurrent.LinkedBlockingQueue;
import java.util.concurrent.TimeUnit;

import lcm.lcm.LCM;
import lcm.lcm.LCMDataInputStream;
import lcm.lcm.LCMEncodable;
import lcm.lcm.LCMSubscriber;
import mrtm_lcm.call_header_t;
import mrtm_lcm.directory_people2office_rep_t;
import mrtm_lcm.directory_people2office_req_t;
import mrtm_lcm.escort_cancel_task_rep_t;
import mrtm_lcm.escort_cancel_task_req_t;
import mrtm_lcm.escort_escort_rep_t;
import mrtm_lcm.escort_escort_req_t;
import mrtm_lcm.reply_header_t;

public class TankApp implements LCMSubscriber {
    // docs/protocol.md, "Tank's local bus"
    static final String PREFIX = "TANK_";
    static final String TARGET = "tank";
    static final byte ACCEPTED = -1;
    static final long RESEND_MS = 100;      // until an ack or the reply
    static final long ACK_TIMEOUT_MS = 500; // no ack by then: the request was not executed
    static final int NOT_FOUND = 12;

    /** The end of a call: status 0 and the reply message, or an error code and its text. */
    static final class Result {
        final int status;
        final String error;
        final byte[] reply;

        Result(int status, String error, byte[] reply) {
            this.status = status;
            this.error = error;
            this.reply = reply;
        }
    }

    final LCM lcm;
    final String caller;
    final String boot;
    long counter = 0;
    final Map<String, BlockingQueue<Object>> waiting = new ConcurrentHashMap<>();

    TankApp(String url, String caller) throws IOException {
        this.lcm = new LCM(url);
        this.caller = caller;
        this.boot = Long.toHexString(new SecureRandom().nextLong() & 0xffffffffL);
        lcm.subscribe(PREFIX + "REP\\." + caller + "\\..*", this);
        lcm.subscribe(PREFIX + "ACK\\." + caller, this);
    }

    // -- the fingerprint of a method (docs/protocol.md, "The method fingerprint") --------

    static String hex(byte[] digest, int chars) {
        StringBuilder out = new StringBuilder();
        for (byte b : digest) {
            out.append(String.format("%02x", b));
        }
        return out.substring(0, chars);
    }

    static String fingerprint(String signature, long requestHash, long replyHash) {
        try {
            MessageDigest sha = MessageDigest.getInstance("SHA-256");
            String method = hex(sha.digest(signature.getBytes(StandardCharsets.UTF_8)), 16);
            ByteBuffer raw = ByteBuffer.allocate(16 + 8 + 8);
            raw.put(method.getBytes(StandardCharsets.US_ASCII));
            raw.putLong(requestHash).putLong(replyHash);
            return hex(sha.digest(raw.array()), 16);
        } catch (NoSuchAlgorithmException e) {
            throw new IllegalStateException(e);
        }
    }

    // -- receiving ---------------------------------------------------------------------

    public void messageReceived(LCM lcm, String channel, LCMDataInputStream ins) {
        try {
            byte[] data = new byte[ins.available()];
            ins.readFully(data);
            String id;
            if (channel.startsWith(PREFIX + "ACK.")) {
                reply_header_t ack = new reply_header_t(data);
                id = ack.id;
                BlockingQueue<Object> q = waiting.get(id);
                if (q != null) {
                    q.add(ack);
                }
                return;
            }
            // every reply struct starts with its reply_header_t, written right after the
            // 8-byte fingerprint: read the id from there
            LCMDataInputStream rest = new LCMDataInputStream(data, 8, data.length - 8);
            reply_header_t header = reply_header_t._decodeRecursiveFactory(rest);
            BlockingQueue<Object> q = waiting.get(header.id);
            if (q != null) {
                q.add(data);
            }
        } catch (IOException e) {
            System.err.println("dropped an unreadable message on " + channel + ": " + e);
        }
    }

    // -- calling -----------------------------------------------------------------------

    call_header_t header(String iface, String method, String fingerprint, double deadlineS) {
        call_header_t h = new call_header_t();
        h.id = caller + "-" + (++counter) + "-" + boot;
        h.caller = caller;
        h.target = TARGET;
        h.iface = iface;
        h.method = method;
        h.fingerprint = fingerprint;
        h.deadline_utime = (long) ((System.currentTimeMillis() / 1000.0 + deadlineS) * 1e6);
        return h;
    }

    static int replyStatus(byte[] reply) throws IOException {
        LCMDataInputStream rest = new LCMDataInputStream(reply, 8, reply.length - 8);
        return reply_header_t._decodeRecursiveFactory(rest).status;
    }

    static String replyError(byte[] reply) throws IOException {
        LCMDataInputStream rest = new LCMDataInputStream(reply, 8, reply.length - 8);
        return reply_header_t._decodeRecursiveFactory(rest).error;
    }

    Result call(call_header_t h, LCMEncodable request) throws IOException, InterruptedException {
        ByteArrayOutputStream buf = new ByteArrayOutputStream();
        request.encode(new DataOutputStream(buf));
        byte[] data = buf.toByteArray();
        String channel = PREFIX + "REQ." + TARGET + "." + h.iface + "." + h.method;
        BlockingQueue<Object> q = new LinkedBlockingQueue<>();
        waiting.put(h.id, q);
        try {
            long start = System.currentTimeMillis();
            long deadline = h.deadline_utime / 1000;
            long step = RESEND_MS;
            boolean accepted = false;
            while (true) {
                lcm.publish(channel, data, 0, data.length);   // the same bytes every time
                long now = System.currentTimeMillis();
                if (now >= deadline) {
                    return new Result(5, "no reply before the deadline", null);
                }
                if (!accepted && now - start >= ACK_TIMEOUT_MS) {
                    return new Result(5, TARGET + " did not accept the request", null);
                }
                Object got = q.poll(Math.min(step, deadline - now), TimeUnit.MILLISECONDS);
                if (got instanceof byte[]) {
                    byte[] reply = (byte[]) got;
                    int status = replyStatus(reply);
                    return new Result(status, replyError(reply), reply);
                }
                if (got instanceof reply_header_t) {
                    reply_header_t ack = (reply_header_t) got;
                    if (ack.status != ACCEPTED) {          // refused: the final answer
                        return new Result(ack.status, ack.error, null);
                    }
                    accepted = true;   // executing: repeat now and then, a reply may be lost
                    step = Math.min(2 * step, ACK_TIMEOUT_MS);
                }
            }
        } finally {
            waiting.remove(h.id);
        }
    }

    static String iso(Instant t) {
        return t.truncatedTo(ChronoUnit.MILLIS).toString();
    }

    Result people2office(String name) throws Exception {
        directory_people2office_req_t req = new directory_people2office_req_t();
        req.header = header("Directory", "people2office", fingerprint(
                "Directory.people2office(string personName)->(string office,string person)",
                directory_people2office_req_t.LCM_FINGERPRINT,
                directory_people2office_rep_t.LCM_FINGERPRINT), 3.0);
        req.personName = name;
        return call(req.header, req);
    }

    Result escort(String room, Instant start, Instant end) throws Exception {
        escort_escort_req_t req = new escort_escort_req_t();
        req.header = header("Escort", "escort", fingerprint(
                "Escort.escort(string room,time start,time end)->(string taskId)",
                escort_escort_req_t.LCM_FINGERPRINT, escort_escort_rep_t.LCM_FINGERPRINT), 3.0);
        req.room = room;
        req.start = iso(start);
        req.end = iso(end);
        return call(req.header, req);
    }

    Result cancelEscort(String taskId) throws Exception {
        escort_cancel_task_req_t req = new escort_cancel_task_req_t();
        req.header = header("Escort", "cancelTask", fingerprint(
                "Escort.cancelTask(string taskId)->(int32 status)",
                escort_cancel_task_req_t.LCM_FINGERPRINT,
                escort_cancel_task_rep_t.LCM_FINGERPRINT), 3.0);
        req.taskId = taskId;
        return call(req.header, req);
    }

    static void fail(String what, Result r) {
        System.out.println(what + " failed: status " + r.status + ": " + r.error);
        System.exit(1);
    }

    public static void main(String[] args) throws Exception {
        String url = "udpm://239.255.76.68:7668?ttl=0";
        String caller = "kiosk";
        String person = "Manuela Veloso";
        String unknown = "Nobody";
        for (int i = 0; i + 1 < args.length; i += 2) {
            switch (args[i]) {
                case "--lcm-url": url = args[i + 1]; break;
                case "--caller": caller = args[i + 1]; break;
                case "--person": person = args[i + 1]; break;
                case "--unknown": unknown = args[i + 1]; break;
                default:
                    System.err.println("unknown option " + args[i]);
                    System.exit(2);
            }
        }
        TankApp app = new TankApp(url, caller);

        Result office = app.people2office(person);
        if (office.status != 0) fail("people2office", office);
        String room = new directory_people2office_rep_t(office.reply).office;
        System.out.println("office: " + room);

        Instant now = Instant.now();
        Result booked = app.escort(room, now, now.plusSeconds(1800));
        if (booked.status != 0) fail("escort", booked);
        String task = new escort_escort_rep_t(booked.reply).taskId;
        System.out.println("taskId: " + task);

        Result cancelled = app.cancelEscort(task);
        if (cancelled.status != 0) fail("cancelTask", cancelled);
        System.out.println("cancel status: " + new escort_cancel_task_rep_t(cancelled.reply).status);

        Result missing = app.people2office(unknown);
        if (missing.status == NOT_FOUND) {
            System.out.println("not found (" + missing.status + "): " + missing.error);
        } else {
            fail("people2office of an unknown person", missing);
        }
        app.lcm.close();
        System.exit(0);
    }
}
