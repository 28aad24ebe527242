// Decodes every message of a recorded log with the Java types lcm-gen built
// for lcm-spy (lcmtypes_cov.jar), as lcm-spy would:
//   java -cp lcm.jar:lcmtypes_cov.jar:. DecodeLog LOG EPISODES
// Prints the messages per channel; exits 1 if one fails to decode or the
// episode summaries are not 0 .. EPISODES-1.
import java.io.ByteArrayInputStream;
import java.io.DataInputStream;
import java.io.EOFException;
import java.util.TreeMap;

public class DecodeLog {
    public static void main(String[] args) throws Exception {
        lcm.logging.Log log = new lcm.logging.Log(args[0], "r");
        int episodes = Integer.parseInt(args[1]);
        TreeMap<String, Integer> counts = new TreeMap<>();
        boolean[] seen = new boolean[episodes];
        int bad = 0;
        while (true) {
            lcm.logging.Log.Event ev;
            try {
                ev = log.readNext();
            } catch (EOFException e) {
                break;
            }
            DataInputStream in = new DataInputStream(new ByteArrayInputStream(ev.data));
            try {
                switch (ev.channel) {
                case "COV_EPISODE": {
                    cov.episode_t m = new cov.episode_t(in);
                    if (m.episode >= 0 && m.episode < episodes) seen[m.episode] = true;
                    break;
                }
                case "COV_EVAL": new cov.eval_t(in); break;
                case "COV_RUN": {
                    cov.run_t m = new cov.run_t(in);
                    if (m.nx < 1 || m.n_phases < 1 || m.field.length != m.n_phases
                        || m.half[0].length != m.nz)
                        throw new java.io.IOException("cov.run_t with an impossible grid");
                    break;
                }
                case "COV_STATE": new cov.state_t(in); break;
                case "COV_ACTION": new cov.action_t(in); break;
                case "COV_DIGEST": new cov.digest_t(in); break;
                case "COV_HEARTBEAT": new cov.heartbeat_t(in); break;
                case "COV_THETA": new cov.theta_t(in); break;
                default: continue;
                }
                counts.merge(ev.channel, 1, Integer::sum);
            } catch (java.io.IOException e) {
                System.err.println("DecodeLog: " + ev.channel + ": " + e.getMessage());
                bad++;
            }
        }
        counts.forEach((k, v) -> System.out.println(k + ": " + v));
        for (int e = 0; e < episodes; e++) {
            if (!seen[e]) {
                System.err.println("DecodeLog: no COV_EPISODE for episode " + e);
                bad++;
            }
        }
        System.exit(bad == 0 && counts.size() == 8 ? 0 : 1);
    }
}
