// Listens with LCM's Java bindings (lcm.jar: lcm-spy's receive path) on
// URL until the well-formed message of covdgram's kind ok-short arrives (a
// COV_HEARTBEAT of 10 bytes), or SECONDS pass (a deadline that only bounds
// a hang). Exit status 0 when it arrived. Sent after the malformed kinds,
// it proves that none of them ended the provider's reader thread (in LCM
// 1.3.1 a fragment of 2^31 bytes or more, or one without its channel,
// threw an unchecked exception there: nothing was received after it).
//   java -cp lcm.jar:. JavaListen URL SECONDS
import lcm.lcm.LCM;
import lcm.lcm.LCMDataInputStream;
import lcm.lcm.LCMSubscriber;

public class JavaListen implements LCMSubscriber {
    volatile int wellFormed = 0, others = 0;

    public void messageReceived(LCM lcm, String channel, LCMDataInputStream ins) {
        if (channel.equals("COV_HEARTBEAT") && ins.available() == 10)
            wellFormed++;
        else
            others++;
    }

    public static void main(String[] args) throws Exception {
        JavaListen me = new JavaListen();
        LCM lcm = new LCM(args[0]);
        lcm.subscribe(".*", me);
        System.out.println("java: listening on " + args[0]);
        System.out.flush();
        long end = System.currentTimeMillis() + 1000L * Integer.parseInt(args[1]);
        while (me.wellFormed == 0 && System.currentTimeMillis() < end)
            Thread.sleep(10); // polls the condition under the deadline
        System.out.println("java: " + me.wellFormed + " well-formed COV_HEARTBEAT, " + me.others
                           + " other messages");
        System.exit(me.wellFormed > 0 ? 0 : 1);
    }
}
